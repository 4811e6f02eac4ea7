#include "stride/analysis/basin.hpp"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include "basin_checkpoint.hpp"
#include "stride/analysis/parallel.hpp"

namespace stride::analysis {

using hybrid::Matrix;
using hybrid::Vector;

std::string_view to_string(BasinSampling sampling) {
  switch (sampling) {
    case BasinSampling::kGrid:
      return "grid";
    case BasinSampling::kRandom:
      return "random";
    case BasinSampling::kHalton:
      return "halton";
  }
  return "unknown";
}

std::string_view to_string(SampleClass c) {
  switch (c) {
    case SampleClass::kConverged:
      return "converged";
    case SampleClass::kFell:
      return "fell";
    case SampleClass::kNoReturn:
      return "no_return";
    case SampleClass::kZeno:
      return "zeno";
    case SampleClass::kSolverFailure:
      return "solver_failure";
    case SampleClass::kNotConverged:
      return "not_converged";
    case SampleClass::kOffSection:
      return "off_section";
  }
  return "unknown";
}

std::optional<SampleClass> parse_sample_class(std::string_view text) {
  for (int i = 0; i < kSampleClassCount; ++i) {
    const auto c = static_cast<SampleClass>(i);
    if (to_string(c) == text) return c;
  }
  return std::nullopt;
}

long BasinOptions::sample_count() const {
  if (sampling != BasinSampling::kGrid) return samples;
  long n = 1;
  for (const int r : resolution) n *= r;
  return n;
}

void BasinOptions::validate() const {
  const auto bad = [](const std::string& why) { throw std::invalid_argument("BasinOptions: " + why); };
  if (axes.empty()) bad("axes must name at least one chart coordinate");
  for (size_t i = 0; i < axes.size(); ++i) {
    if (axes[i] < 0) bad("axes must be >= 0, got " + std::to_string(axes[i]));
    for (size_t j = 0; j < i; ++j) {
      if (axes[j] == axes[i]) bad("axis " + std::to_string(axes[i]) + " is listed twice");
    }
  }
  const size_t k = axes.size();
  if (lower.size() != k || upper.size() != k) {
    bad("lower and upper need one value per axis: expected " + std::to_string(k) + ", got " +
        std::to_string(lower.size()) + " and " + std::to_string(upper.size()));
  }
  for (size_t i = 0; i < k; ++i) {
    if (!std::isfinite(lower[i]) || !std::isfinite(upper[i]) || !(lower[i] < upper[i])) {
      bad("range " + std::to_string(i) + " must be finite with lower < upper");
    }
  }
  constexpr long kMaxSamples = 100'000'000;
  if (sampling == BasinSampling::kGrid) {
    if (resolution.size() != k) {
      bad("resolution needs one value per axis: expected " + std::to_string(k) + ", got " +
          std::to_string(resolution.size()));
    }
    double n = 1.0;
    for (const int r : resolution) {
      if (r < 2) bad("resolution must be >= 2 points per axis, got " + std::to_string(r));
      n *= r;
    }
    if (n > static_cast<double>(kMaxSamples)) bad("the grid has more than 1e8 points");
    if (line_axis < 0 || static_cast<size_t>(line_axis) >= k) {
      bad("line_axis must index axes (0.." + std::to_string(k - 1) + "), got " + std::to_string(line_axis));
    }
  } else {
    if (samples < 1 || samples > kMaxSamples)
      bad("samples must be in [1, 1e8], got " + std::to_string(samples));
    if (sampling == BasinSampling::kHalton && k > 32) bad("Halton sampling supports at most 32 axes");
  }
  if (max_steps < 1) bad("max_steps must be >= 1, got " + std::to_string(max_steps));
  if (!(tolerance > 0.0) || !std::isfinite(tolerance)) bad("tolerance must be positive and finite");
  if (!(divergence_bound > tolerance)) bad("divergence_bound must exceed tolerance");
  if (threads < 0) bad("threads must be >= 0, got " + std::to_string(threads));
  if (!(progress_interval >= 0.0) || !std::isfinite(progress_interval)) {
    bad("progress_interval must be >= 0 and finite");
  }
}

PoincareMapFactory make_map_factory(std::shared_ptr<const hybrid::HybridSystem> system, Section section,
                                    PoincareOptions options) {
  options.validate();
  return [system = std::move(system), section = std::move(section), options = std::move(options)] {
    return std::make_unique<PoincareMap>(system, section, options);
  };
}

namespace {

double grid_coordinate(double lower, double upper, int resolution, int k) {
  return std::lerp(lower, upper, static_cast<double>(k) / static_cast<double>(resolution - 1));
}

double radical_inverse(std::uint64_t i, unsigned base) {
  double f = 1.0, r = 0.0;
  while (i > 0) {
    f /= base;
    r += f * static_cast<double>(i % base);
    i /= base;
  }
  return r;
}

constexpr unsigned kPrimes[32] = {2,  3,  5,  7,  11, 13, 17, 19, 23, 29,  31,  37,  41,  43,  47,  53,
                                  59, 61, 67, 71, 73, 79, 83, 89, 97, 101, 103, 107, 109, 113, 127, 131};

double chart_distance(const Vector& a, const Vector& b) { return (a - b).lpNorm<Eigen::Infinity>(); }

SampleClass class_of(ReturnFailure f) {
  switch (f) {
    case ReturnFailure::kFell:
      return SampleClass::kFell;
    case ReturnFailure::kNoReturn:
      return SampleClass::kNoReturn;
    case ReturnFailure::kZeno:
      return SampleClass::kZeno;
    case ReturnFailure::kNone:  // not reached
    case ReturnFailure::kNonFinite:
    case ReturnFailure::kSolverFailure:
      break;
  }
  return SampleClass::kSolverFailure;
}

/// One sample: put it on the section, iterate the map, classify.
BasinSample evaluate_sample(PoincareMap& map, const Vector& zstar, const BasinOptions& o,
                            const Matrix& points, long index) {
  Vector z = zstar;
  for (size_t a = 0; a < o.axes.size(); ++a) z[o.axes[a]] = points(index, static_cast<Eigen::Index>(a));
  BasinSample s;
  s.distance = chart_distance(z, zstar);
  Vector x;
  try {
    x = map.from_chart(z);
  } catch (const std::exception&) {
    s.result = SampleClass::kOffSection;
    return s;
  }
  if (s.distance <= o.tolerance) {
    s.result = SampleClass::kConverged;
    return s;
  }
  for (int k = 1; k <= o.max_steps; ++k) {
    s.steps = k;
    PoincareReturn r;
    try {
      r = map.evaluate(x);
    } catch (const std::exception&) {  // a model callback threw, or a non-finite state
      s.result = SampleClass::kSolverFailure;
      return s;
    }
    if (!r.ok()) {
      s.result = class_of(r.failure);
      return s;
    }
    if (!r.state.allFinite()) {
      s.result = SampleClass::kSolverFailure;
      return s;
    }
    s.distance = chart_distance(map.to_chart(r.state), zstar);
    if (s.distance <= o.tolerance) {
      s.result = SampleClass::kConverged;
      return s;
    }
    if (s.distance > o.divergence_bound) {
      s.result = SampleClass::kNoReturn;
      return s;
    }
    x = r.state;
  }
  s.result = SampleClass::kNotConverged;
  return s;
}

}  // namespace

Matrix basin_sample_points(const BasinOptions& o) {
  o.validate();
  const long n = o.sample_count();
  const auto k = static_cast<Eigen::Index>(o.axes.size());
  Matrix p(n, k);
  switch (o.sampling) {
    case BasinSampling::kGrid: {
      std::vector<int> idx(static_cast<size_t>(k), 0);
      for (long i = 0; i < n; ++i) {
        for (Eigen::Index a = 0; a < k; ++a) {
          const auto ua = static_cast<size_t>(a);
          p(i, a) = grid_coordinate(o.lower[ua], o.upper[ua], o.resolution[ua], idx[ua]);
        }
        for (Eigen::Index a = k - 1; a >= 0; --a) {  // row-major: the last axis fastest
          const auto ua = static_cast<size_t>(a);
          if (++idx[ua] < o.resolution[ua]) break;
          idx[ua] = 0;
        }
      }
      break;
    }
    case BasinSampling::kRandom: {
      std::mt19937_64 rng(o.seed);
      for (long i = 0; i < n; ++i) {
        for (Eigen::Index a = 0; a < k; ++a) {
          const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;  // [0, 1)
          const auto ua = static_cast<size_t>(a);
          p(i, a) = o.lower[ua] + (o.upper[ua] - o.lower[ua]) * u;
        }
      }
      break;
    }
    case BasinSampling::kHalton: {
      for (long i = 0; i < n; ++i) {
        for (Eigen::Index a = 0; a < k; ++a) {
          const double u = radical_inverse(static_cast<std::uint64_t>(i + 1), kPrimes[a]);
          const auto ua = static_cast<size_t>(a);
          p(i, a) = o.lower[ua] + (o.upper[ua] - o.lower[ua]) * u;
        }
      }
      break;
    }
  }
  return p;
}

namespace {

/// Chart reference at the orbit, z*, and the checks shared by the entry points.
Vector prepare_map(PoincareMap& map, const Vector& orbit_state) {
  if (orbit_state.size() != map.dimension()) {
    throw std::invalid_argument("basin: the orbit state must have the section mode's dimension: expected " +
                                std::to_string(map.dimension()) + ", got " +
                                std::to_string(orbit_state.size()));
  }
  if (!orbit_state.allFinite()) throw std::invalid_argument("basin: the orbit state is not finite");
  map.set_reference(orbit_state);
  const double scale = std::max(1.0, orbit_state.lpNorm<Eigen::Infinity>());
  const double g = map.constraint(orbit_state);
  if (!(std::abs(g) <= 1e-6 * scale)) {
    throw std::invalid_argument("basin: the orbit state is not on the section (constraint residual " +
                                std::to_string(g) + ")");
  }
  return map.to_chart(orbit_state);
}

}  // namespace

Vector basin_orbit_chart(const PoincareMapFactory& factory, const Vector& orbit_state) {
  if (!factory) throw std::invalid_argument("basin: the map factory is empty");
  const std::unique_ptr<PoincareMap> map = factory();
  if (!map) throw std::invalid_argument("basin: the map factory returned null");
  return prepare_map(*map, orbit_state);
}

std::vector<BasinSample> evaluate_basin_samples(const PoincareMapFactory& factory, const Vector& orbit_state,
                                                const BasinOptions& options, const std::vector<long>& indices,
                                                long* resumed) {
  options.validate();
  if (!factory) throw std::invalid_argument("basin: the map factory is empty");
  const long total = options.sample_count();
  for (const long i : indices) {
    if (i < 0 || i >= total) {
      throw std::invalid_argument("basin: sample index " + std::to_string(i) + " out of range [0, " +
                                  std::to_string(total) + ")");
    }
  }
  // The first map: checks the orbit and the axes, and identifies the run.
  std::vector<std::unique_ptr<PoincareMap>> maps;
  maps.push_back(factory());
  if (!maps.front()) throw std::invalid_argument("basin: the map factory returned null");
  const Vector zstar = prepare_map(*maps.front(), orbit_state);
  for (const int a : options.axes) {
    if (a >= zstar.size()) {
      throw std::invalid_argument("basin: axis " + std::to_string(a) +
                                  " is not a chart coordinate: expected < " + std::to_string(zstar.size()) +
                                  ", got " + std::to_string(a));
    }
  }
  const Matrix points = basin_sample_points(options);

  std::vector<char> done(static_cast<size_t>(total), 0);
  std::vector<BasinSample> all(static_cast<size_t>(total));
  std::unique_ptr<detail::Checkpoint> checkpoint;
  if (!options.checkpoint.empty()) {
    const std::uint64_t hash = detail::fnv1a(detail::run_identity(options, orbit_state, *maps.front()));
    checkpoint = std::make_unique<detail::Checkpoint>(options.checkpoint, hash, total, done, all);
  }

  std::vector<long> pending;  // positions in `indices` still to compute
  long from_checkpoint = 0;
  for (size_t pos = 0; pos < indices.size(); ++pos) {
    if (done[static_cast<size_t>(indices[pos])])
      ++from_checkpoint;
    else
      pending.push_back(static_cast<long>(pos));
  }
  if (resumed) *resumed = from_checkpoint;

  const auto n_total = static_cast<long>(indices.size());
  const auto t0 = std::chrono::steady_clock::now();
  std::atomic<long> computed{0};
  const auto report = [&](bool finished) {
    if (!options.on_progress) return;
    BasinProgress p;
    p.elapsed_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const long c = computed.load();
    p.done = finished ? n_total : from_checkpoint + c;
    p.total = n_total;
    p.rate = p.elapsed_seconds > 0 ? static_cast<double>(c) / p.elapsed_seconds : 0.0;
    p.finished = finished;
    options.on_progress(p);
  };

  std::vector<BasinSample> out(indices.size());
  for (size_t pos = 0; pos < indices.size(); ++pos) out[pos] = all[static_cast<size_t>(indices[pos])];
  if (pending.empty()) {
    report(true);
    return out;
  }

  // One map per worker, built here on the calling thread (the factory need not be thread-safe).
  const int workers = static_cast<int>(
      std::min<long>({resolve_threads(options.threads), static_cast<long>(pending.size()), 1024L}));
  for (int t = 1; t < workers; ++t) {
    maps.push_back(factory());
    if (!maps.back()) throw std::invalid_argument("basin: the map factory returned null");
    prepare_map(*maps.back(), orbit_state);
  }
  // Every sample's outcome depends only on the sample, so which worker computes it does not
  // matter for the result; parallel_for's fixed assignment keeps the runs reproducible anyway.
  const auto body = [&](long j, int worker) {
    const auto pos = static_cast<size_t>(pending[static_cast<size_t>(j)]);
    const long index = indices[pos];
    const BasinSample s = evaluate_sample(*maps[static_cast<size_t>(worker)], zstar, options, points, index);
    out[pos] = s;
    if (checkpoint) checkpoint->append(index, s);
    computed.fetch_add(1, std::memory_order_relaxed);
  };
  ParallelTicker ticker;
  if (options.on_progress) ticker.tick = [&] { report(false); };
  ticker.interval_seconds = options.progress_interval;
  parallel_for(static_cast<long>(pending.size()), workers, body, ticker);
  report(true);
  return out;
}

BasinResult summarize_basin(const Vector& orbit_chart, const BasinOptions& o,
                            std::vector<BasinSample> samples) {
  o.validate();
  const long n = o.sample_count();
  if (static_cast<long>(samples.size()) != n) {
    throw std::invalid_argument("summarize_basin: expected " + std::to_string(n) + " outcomes, got " +
                                std::to_string(samples.size()));
  }
  for (const int a : o.axes) {
    if (a >= orbit_chart.size()) {
      throw std::invalid_argument("summarize_basin: axis " + std::to_string(a) +
                                  " outside the chart (dimension " + std::to_string(orbit_chart.size()) +
                                  ")");
    }
  }
  BasinResult r;
  r.orbit_chart = orbit_chart;
  r.axes = o.axes;
  r.points = basin_sample_points(o);
  r.samples = std::move(samples);
  for (const BasinSample& s : r.samples) ++r.counts[static_cast<size_t>(s.result)];
  r.basin_fraction = static_cast<double>(r.count(SampleClass::kConverged)) / static_cast<double>(n);

  if (o.sampling != BasinSampling::kGrid) return r;
  // The grid line along axes[line_axis] nearest the orbit in the other axes.
  const size_t k = o.axes.size();
  const auto la = static_cast<size_t>(o.line_axis);
  std::vector<int> fixed(k, 0);
  BasinExtent& e = r.extent;
  e.axis = o.axes[la];
  e.orbit = orbit_chart[e.axis];
  for (size_t a = 0; a < k; ++a) {
    if (a == la) continue;
    const double target = orbit_chart[o.axes[a]];
    double best = std::numeric_limits<double>::infinity();
    for (int j = 0; j < o.resolution[a]; ++j) {
      const double d = std::abs(grid_coordinate(o.lower[a], o.upper[a], o.resolution[a], j) - target);
      if (d < best) {
        best = d;
        fixed[a] = j;
      }
    }
    e.offset = std::max(e.offset, best);
  }
  std::vector<long> line(static_cast<size_t>(o.resolution[la]));
  for (int j = 0; j < o.resolution[la]; ++j) {
    std::vector<int> idx = fixed;
    idx[la] = j;
    long flat = 0;
    for (size_t a = 0; a < k; ++a) flat = flat * o.resolution[a] + idx[a];
    line[static_cast<size_t>(j)] = flat;
  }
  e.line_samples = static_cast<long>(line.size());
  const auto coord = [&](size_t j) { return r.points(line[j], static_cast<Eigen::Index>(la)); };
  const auto converged = [&](size_t j) {
    return r.samples[static_cast<size_t>(line[j])].result == SampleClass::kConverged;
  };
  size_t nearest = 0;
  for (size_t j = 1; j < line.size(); ++j) {
    if (std::abs(coord(j) - e.orbit) < std::abs(coord(nearest) - e.orbit)) nearest = j;
  }
  if (!converged(nearest)) return r;
  size_t lo = nearest, hi = nearest;
  while (lo > 0 && converged(lo - 1)) --lo;
  while (hi + 1 < line.size() && converged(hi + 1)) ++hi;
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  e.valid = true;
  e.lo = coord(lo);
  e.hi = coord(hi);
  e.lo_outer = lo > 0 ? coord(lo - 1) : kNaN;
  e.hi_outer = hi + 1 < line.size() ? coord(hi + 1) : kNaN;
  e.relative_size = e.orbit != 0.0 ? (e.hi - e.lo) / std::abs(e.orbit) : kNaN;
  return r;
}

BasinResult basin_of_attraction(const PoincareMapFactory& factory, const Vector& orbit_state,
                                const BasinOptions& options) {
  options.validate();
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<long> indices(static_cast<size_t>(options.sample_count()));
  for (size_t i = 0; i < indices.size(); ++i) indices[i] = static_cast<long>(i);
  long resumed = 0;
  std::vector<BasinSample> samples = evaluate_basin_samples(factory, orbit_state, options, indices, &resumed);
  BasinResult r = summarize_basin(basin_orbit_chart(factory, orbit_state), options, std::move(samples));
  r.resumed = resumed;
  r.computed = static_cast<long>(indices.size()) - resumed;
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

BasinResult basin_of_attraction(const PoincareMapFactory& factory, const PeriodicOrbit& orbit,
                                const BasinOptions& options) {
  if (orbit.state.size() == 0) throw std::invalid_argument("basin: the periodic orbit has no state");
  return basin_of_attraction(factory, orbit.state, options);
}

namespace {
std::string shortest(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}
}  // namespace

void write_basin_csv(const BasinResult& result, const std::filesystem::path& path,
                     const std::vector<std::string>& axis_names) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error("cannot write " + path.string());
  out << "index";
  for (size_t a = 0; a < result.axes.size(); ++a) {
    out << ',' << (a < axis_names.size() ? axis_names[a] : "z" + std::to_string(result.axes[a]));
  }
  out << ",class,steps,distance\n";
  for (size_t i = 0; i < result.samples.size(); ++i) {
    out << i;
    for (Eigen::Index a = 0; a < result.points.cols(); ++a)
      out << ',' << shortest(result.points(static_cast<Eigen::Index>(i), a));
    const BasinSample& s = result.samples[i];
    out << ',' << to_string(s.result) << ',' << s.steps << ',' << shortest(s.distance) << '\n';
  }
  out.close();
  if (!out) throw std::runtime_error("error while writing " + path.string());
}

}  // namespace stride::analysis
