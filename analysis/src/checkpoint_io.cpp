#include "stride/analysis/checkpoint_io.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace stride::analysis {
namespace {

[[noreturn]] void fail(const std::string& label, const std::filesystem::path& path, const std::string& why) {
  throw std::runtime_error(label + " " + path.string() + ": " + why);
}

}  // namespace

std::string read_checkpoint_text(const std::filesystem::path& path, const std::string& label) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return {};
  if (!std::filesystem::is_regular_file(path, ec)) fail(label, path, "exists and is not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(label, path, "cannot be read");
  std::ostringstream all;
  all << in.rdbuf();
  return all.str();
}

void write_checkpoint_text(int fd, std::string_view text, const std::filesystem::path& path,
                           const std::string& label) {
  while (!text.empty()) {
    const ssize_t n = ::write(fd, text.data(), text.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      fail(label, path, std::string("write failed: ") + std::strerror(errno));
    }
    text.remove_prefix(static_cast<std::size_t>(n));
  }
}

}  // namespace stride::analysis
