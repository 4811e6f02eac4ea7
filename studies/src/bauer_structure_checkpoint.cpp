#include "bauer_structure_checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "stride/analysis/checkpoint_io.hpp"

namespace stride::studies::detail {

using analysis::read_checkpoint_text;
using analysis::write_checkpoint_text;

namespace {

constexpr std::string_view kMagic = "stride-structure-checkpoint 1 ";

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& why) {
  throw std::runtime_error("structure checkpoint " + path.string() + ": " + why);
}

std::string hex64(std::uint64_t h) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%016" PRIx64, h);
  return buf;
}

// "<key> | <numbers>" → key and record; false if malformed.
bool parse_body(const std::string& body, std::string& key, std::vector<double>& record) {
  const std::size_t bar = body.find(" | ");
  if (bar == std::string::npos) return false;
  key = body.substr(0, bar);
  std::istringstream in(body.substr(bar + 3));
  std::string word;
  record.clear();
  while (in >> word) {
    char* end = nullptr;
    const double v = std::strtod(word.c_str(), &end);
    if (end == word.c_str() || *end != '\0') return false;
    record.push_back(v);
  }
  return !key.empty();
}

}  // namespace

StructureCheckpoint::StructureCheckpoint(const std::filesystem::path& path, std::uint64_t hash, bool writer)
    : path_(path) {
  const std::string header = std::string(kMagic) + "hash=" + hex64(hash) + "\n";
  std::string text = read_checkpoint_text(path, "structure checkpoint");
  std::size_t keep = 0;
  const std::size_t header_end = text.find('\n');
  if (header_end == std::string::npos) {
    if (header.compare(0, text.size(), text) != 0)
      fail(path, "is not a stride structure checkpoint; delete it or choose another file");
    text.clear();
  } else {
    const std::string first = text.substr(0, header_end + 1);
    if (first.compare(0, kMagic.size(), kMagic) != 0)
      fail(path, "is not a stride structure checkpoint; delete it or choose another file");
    if (first != header)
      fail(path,
           "belongs to another structure search (" + first.substr(kMagic.size(), 21) +
               ", this search has hash=" + hex64(hash) +
               "): its resolution, speeds, inner or mesh options differ; delete it or choose another file");
    keep = header_end + 1;
    long line_number = 1;
    while (keep < text.size()) {
      const std::size_t end = text.find('\n', keep);
      if (end == std::string::npos) break;  // killed mid-line: dropped
      ++line_number;
      const std::string line = text.substr(keep, end - keep);
      std::string key;
      std::vector<double> record;
      const bool ok = line.size() > 17 && line[16] == ' ' &&
                      hex64(analysis::fnv1a(line.substr(17))) == line.substr(0, 16) &&
                      parse_body(line.substr(17), key, record);
      if (!ok)
        fail(path, "line " + std::to_string(line_number) +
                       " is corrupt or was edited (its checksum or format does not match); the search "
                       "cannot trust it — delete the file to start afresh");
      records_[key] = std::move(record);
      keep = end + 1;
    }
  }
  if (!writer) return;
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) fail(path, std::string("cannot be opened for writing: ") + std::strerror(errno));
  if ((keep < text.size() || text.empty()) && ::ftruncate(fd_, static_cast<off_t>(keep)) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    fail(path, "cannot be truncated: " + why);
  }
  if (keep == 0) {
    try {
      write_checkpoint_text(fd_, header, path, "structure checkpoint");
    } catch (...) {
      ::close(fd_);
      fd_ = -1;
      throw;
    }
  }
}

StructureCheckpoint::~StructureCheckpoint() {
  if (fd_ >= 0) ::close(fd_);
}

const std::vector<double>* StructureCheckpoint::find(const std::string& key) const {
  const auto it = records_.find(key);
  return it == records_.end() ? nullptr : &it->second;
}

void StructureCheckpoint::append(const std::string& key, const std::vector<double>& record) {
  records_[key] = record;
  if (fd_ < 0) return;
  std::string body = key + " |";
  for (const double v : record) body += ' ' + hex_double(v);
  const std::string line = hex64(analysis::fnv1a(body)) + ' ' + body + '\n';
  write_checkpoint_text(fd_, line, path_, "structure checkpoint");
  if (::fsync(fd_) != 0) fail(path_, std::string("fsync failed: ") + std::strerror(errno));
}

}  // namespace stride::studies::detail
