#include "basin_checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "stride/analysis/checkpoint_io.hpp"
#include "stride/analysis/checksum.hpp"

namespace stride::analysis::detail {
namespace {

constexpr std::string_view kMagic = "stride-basin-checkpoint 1 ";

std::string hex(double v) { return hex_double(v); }

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& why) {
  throw std::runtime_error("basin checkpoint " + path.string() + ": " + why);
}

void write_all(int fd, std::string_view text, const std::filesystem::path& path) {
  write_checkpoint_text(fd, text, path, "basin checkpoint");
}

/// Parses "<index> <class> <steps> <distance>"; false if malformed.
bool parse_line(std::string_view text, long total, long& index, BasinSample& sample) {
  std::istringstream in{std::string(text)};
  std::string cls, dist, extra;
  if (!(in >> index >> cls >> sample.steps >> dist) || (in >> extra)) return false;
  if (index < 0 || index >= total || sample.steps < 0) return false;
  const auto c = parse_sample_class(cls);
  if (!c) return false;
  sample.result = *c;
  char* end = nullptr;
  sample.distance = std::strtod(dist.c_str(), &end);
  return end != nullptr && *end == '\0';
}

}  // namespace

std::string run_identity(const BasinOptions& o, const hybrid::Vector& orbit_state, const PoincareMap& map) {
  std::ostringstream s;
  s << "stride-basin v1\nsampling " << to_string(o.sampling) << "\naxes";
  for (const int a : o.axes) s << ' ' << a;
  s << "\nlower";
  for (const double v : o.lower) s << ' ' << hex(v);
  s << "\nupper";
  for (const double v : o.upper) s << ' ' << hex(v);
  if (o.sampling == BasinSampling::kGrid) {
    s << "\nresolution";
    for (const int r : o.resolution) s << ' ' << r;
  } else {
    s << "\nsamples " << o.samples;
    if (o.sampling == BasinSampling::kRandom) s << "\nseed " << o.seed;
  }
  s << "\nmax_steps " << o.max_steps << "\ntolerance " << hex(o.tolerance) << "\ndivergence_bound "
    << hex(o.divergence_bound) << "\norbit";
  for (Eigen::Index i = 0; i < orbit_state.size(); ++i) s << ' ' << hex(orbit_state[i]);
  const PoincareOptions& p = map.options();
  const hybrid::SimulatorOptions& q = p.simulator;
  s << "\nmap dimension " << map.dimension() << " mode " << map.section_mode() << " guard "
    << map.section_guard() << " event " << map.is_event_section() << " crossings " << p.crossings
    << " max_time " << hex(p.max_time) << "\nfailure_guards";
  for (const std::string& g : p.failure_guards) s << ' ' << g.size() << ':' << g;
  s << "\nsimulator backend " << static_cast<int>(q.backend) << " rtol " << hex(q.rtol) << " atol "
    << hex(q.atol) << " atol_vector";
  for (Eigen::Index i = 0; i < q.atol_vector.size(); ++i) s << ' ' << hex(q.atol_vector[i]);
  s << " max_step " << hex(q.max_step) << " initial_step " << hex(q.initial_step) << " max_steps_per_segment "
    << q.max_steps_per_segment << " method " << static_cast<int>(q.cvode_method) << " linear_solver "
    << static_cast<int>(q.linear_solver) << " band " << q.band_upper << ' ' << q.band_lower << " stepper "
    << static_cast<int>(q.odeint_stepper) << " max_events " << q.max_events << " zeno "
    << hex(q.zeno_min_interval) << ' ' << q.zeno_event_count << ' ' << q.zeno_unresolved_count
    << " simultaneity " << hex(q.simultaneity_tolerance) << " rearm " << hex(q.rearm_tolerance);
  s << "\ntag " << o.checkpoint_tag.size() << ':' << o.checkpoint_tag << "\n";
  return s.str();
}

std::string Checkpoint::header(std::uint64_t hash, long total) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "%shash=%016" PRIx64 " samples=%ld\n", kMagic.data(), hash, total);
  return buf;
}

std::string Checkpoint::line(long index, const BasinSample& sample) {
  return std::to_string(index) + ' ' + std::string(to_string(sample.result)) + ' ' +
         std::to_string(sample.steps) + ' ' + hex(sample.distance) + '\n';
}

Checkpoint::Checkpoint(const std::filesystem::path& path, std::uint64_t hash, long total,
                       std::vector<char>& done, std::vector<BasinSample>& outcomes)
    : path_(path) {
  const std::string expected = header(hash, total);
  std::string text = read_checkpoint_text(path, "basin checkpoint");
  // The valid prefix of the file: the header and every complete line after it.
  size_t keep = 0;
  const size_t header_end = text.find('\n');
  if (header_end == std::string::npos) {
    // Empty, or killed while writing the header: start afresh if it is a prefix of ours.
    if (expected.compare(0, text.size(), text) != 0) {
      fail(path, "is not a stride basin checkpoint (it does not start with '" + std::string(kMagic) +
                     "'); delete it or choose another file");
    }
    text.clear();
  } else {
    const std::string first = text.substr(0, header_end + 1);
    if (first.compare(0, kMagic.size(), kMagic) != 0) {
      fail(path, "is not a stride basin checkpoint (it does not start with '" + std::string(kMagic) +
                     "'); delete it or choose another file");
    }
    if (first != expected) {
      std::string got = first.substr(kMagic.size());
      got.pop_back();
      std::string want = expected.substr(kMagic.size());
      want.pop_back();
      fail(path,
           "belongs to a different basin run (" + got + ", this run has " + want +
               "): its options, orbit, map settings or scenario differ; delete it or choose another file");
    }
    keep = header_end + 1;
    long line_number = 1;
    while (keep < text.size()) {
      const size_t end = text.find('\n', keep);
      if (end == std::string::npos) break;  // an incomplete last line: dropped below
      ++line_number;
      long index = 0;
      BasinSample sample;
      if (!parse_line(std::string_view(text).substr(keep, end - keep), total, index, sample)) {
        fail(path,
             "line " + std::to_string(line_number) + " is corrupt: '" + text.substr(keep, end - keep) + "'");
      }
      const auto i = static_cast<size_t>(index);
      if (done[i] && !(outcomes[i] == sample)) {
        fail(path, "line " + std::to_string(line_number) + " contradicts an earlier line for sample " +
                       std::to_string(index));
      }
      done[i] = 1;
      outcomes[i] = sample;
      keep = end + 1;
    }
  }
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) fail(path, std::string("cannot be opened for writing: ") + std::strerror(errno));
  if (keep < text.size() || text.empty()) {
    if (::ftruncate(fd_, static_cast<off_t>(keep)) != 0) {
      const std::string why = std::strerror(errno);
      ::close(fd_);
      fail(path, "cannot be truncated: " + why);
    }
  }
  if (keep == 0) write_all(fd_, expected, path_);
}

Checkpoint::~Checkpoint() {
  if (fd_ >= 0) ::close(fd_);
}

void Checkpoint::append(long index, const BasinSample& sample) {
  const std::string text = line(index, sample);
  const std::lock_guard<std::mutex> lock(mutex_);
  write_all(fd_, text, path_);
}

}  // namespace stride::analysis::detail
