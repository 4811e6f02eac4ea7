#pragma once
/// \file basin.hpp
/// Basins of attraction of a periodic orbit on its Poincaré section, by full simulation:
/// sample initial conditions on the section (a regular grid on a slice of the chart
/// coordinates, or random / Halton points in a box), iterate the Poincaré map, classify each
/// sample, and measure the extent of the basin along a line through the orbit (the relative
/// basin size s_B of Bauer et al. 2016, eq. (62)).
///
/// Work is spread over threads (one PoincareMap each, from a factory); every sample's outcome
/// depends only on the sample, so the result is bit-for-bit the same for any thread count and
/// any split of the samples (`evaluate_basin_samples` on a subset is the hook for MPI, which
/// lives in the command-line program, not here). An optional checkpoint file records every
/// finished sample so that a killed run resumes where it stopped.

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "stride/analysis/periodic_orbit.hpp"

namespace stride::analysis {

/// How the initial conditions are placed in the box spanned by `BasinOptions::axes`.
enum class BasinSampling {
  kGrid,    ///< regular grid, `resolution[i]` points per axis, end points included, row-major
            ///< (the last axis varies fastest)
  kRandom,  ///< `samples` uniform points from std::mt19937_64 seeded with `seed`
  kHalton,  ///< the first `samples` points (from index 1) of the Halton sequence in bases
            ///< 2, 3, 5, 7, ... (low discrepancy; `seed` is not used)
};
std::string_view to_string(BasinSampling sampling);

/// What became of one sample.
enum class SampleClass : std::uint8_t {
  kConverged,      ///< came within `tolerance` of the orbit (chart coordinates, ∞-norm)
  kFell,           ///< a failure guard fired (ReturnFailure::kFell)
  kNoReturn,       ///< no return to the section (kNoReturn), or left the `divergence_bound`
  kZeno,           ///< events accumulated (kZeno)
  kSolverFailure,  ///< the integrator failed, a value was not finite, or a callback threw
  kNotConverged,   ///< `max_steps` returns without coming within `tolerance`
  kOffSection,     ///< the sample could not be put on the section (from_chart failed)
};
inline constexpr int kSampleClassCount = 7;
/// "converged", "fell", "no_return", "zeno", "solver_failure", "not_converged", "off_section".
std::string_view to_string(SampleClass c);
/// The inverse of to_string(SampleClass); nullopt for any other text.
std::optional<SampleClass> parse_sample_class(std::string_view text);

/// How far a basin computation has got, for BasinOptions::on_progress.
struct BasinProgress {
  long done = 0;                 ///< samples finished, those taken from the checkpoint included
  long total = 0;                ///< samples of this call (the `indices` of evaluate_basin_samples)
  double elapsed_seconds = 0.0;  ///< [s] wall time since the sampling began
  double rate = 0.0;             ///< [1/s] samples computed by this call per second (checkpoint excluded)
  bool finished = false;         ///< the last call of the run: done == total
};

/// Receives BasinProgress reports (see BasinOptions::on_progress).
using BasinProgressCallback = std::function<void(const BasinProgress&)>;

/// Settings of `basin_of_attraction`; `validate()` throws std::invalid_argument on nonsense.
struct BasinOptions {
  BasinSampling sampling = BasinSampling::kGrid;
  /// Chart coordinates (indices into PoincareMap::to_chart) the samples vary; the other chart
  /// coordinates stay at the orbit's. One axis: a line; two: a slice; more: a box.
  std::vector<int> axes{0};
  std::vector<double> lower{0.0};  ///< box, absolute chart coordinates, one per axis
  std::vector<double> upper{1.0};
  std::vector<int> resolution{11};  ///< kGrid: points per axis (>= 2)
  long samples = 100;               ///< kRandom, kHalton: number of points
  std::uint64_t seed = 1;           ///< kRandom

  int max_steps = 50;       ///< N: Poincaré-map iterations per sample
  double tolerance = 1e-6;  ///< converged when ‖z_k − z*‖∞ <= tolerance (chart coordinates)
  /// A sample whose iterate is farther than this from the orbit (‖z_k − z*‖∞) is classified
  /// kNoReturn (diverged) at once. Infinite: never.
  double divergence_bound = std::numeric_limits<double>::infinity();
  /// kGrid: the axis (index into `axes`) of the line along which the basin's extent is
  /// measured: the grid line parallel to it nearest the orbit in the other axes.
  int line_axis = 0;

  int threads = 1;  ///< worker threads (>= 1); 0: all cores (resolve_threads, parallel.hpp)
  /// Optional checkpoint file: finished samples are appended to it (one flushed line each) and
  /// a run with the same options skips the samples it holds. Empty: none.
  std::filesystem::path checkpoint;
  /// Extra identity of the run hashed into the checkpoint header together with the options,
  /// the orbit and the Poincaré-map settings (e.g. the model's name and parameters, which the
  /// library cannot see): a checkpoint with another hash is refused.
  std::string checkpoint_tag;
  /// Progress reports (the library draws nothing; `stride basin` draws a bar from them). Called
  /// from the calling thread only, never concurrently: at most every `progress_interval` while
  /// samples are computed, and once at the end with done == total and `finished` (also when
  /// every sample came from the checkpoint). Not called at the end when the run throws. Empty:
  /// no reports.
  BasinProgressCallback on_progress;
  double progress_interval = 0.2;  ///< [s] minimum time between two reports while running (>= 0)

  /// Number of samples the options describe.
  [[nodiscard]] long sample_count() const;
  void validate() const;
};

/// The outcome of one sample. Depends only on the sample's coordinates and the settings.
struct BasinSample {
  SampleClass result = SampleClass::kNotConverged;
  int steps = 0;          ///< map iterations done: to converge (kConverged) or until it stopped
  double distance = 0.0;  ///< ‖z − z*‖∞ at the last iterate reached (the sample itself if none)
  friend bool operator==(const BasinSample&, const BasinSample&) = default;
};

/// The extent of the basin along a line through the orbit (kGrid only): the connected run of
/// converged line samples that contains the line sample nearest the orbit.
struct BasinExtent {
  bool valid = false;   ///< false if the sampling is not a grid or the nearest sample did not converge
  int axis = 0;         ///< the chart coordinate of the line
  double orbit = 0.0;   ///< the orbit's coordinate z*_axis
  double offset = 0.0;  ///< ∞-distance of the grid line from the orbit in the other axes (0 for 1-D)
  double lo = 0.0;      ///< smallest converged coordinate of the run
  double hi = 0.0;      ///< largest
  /// The first non-converged line sample beyond lo (hi); NaN when the run reaches the end of
  /// the range, i.e. the basin may extend farther (the bound is then a lower bound on it).
  double lo_outer = 0.0;
  double hi_outer = 0.0;
  /// Relative basin size s_B = (hi − lo) / |z*_axis| (Bauer, Fenske, Mombaur 2016, eq. (62):
  /// s_B = (L1max − L1min) / L1*, there for the step length); NaN if z*_axis = 0.
  double relative_size = 0.0;
  long line_samples = 0;  ///< samples on the line
};

/// Everything a basin computation produces.
struct BasinResult {
  hybrid::Vector orbit_chart;  ///< z*, the orbit in the map's chart (reference = the orbit)
  std::vector<int> axes;
  hybrid::Matrix points;  ///< samples × axes.size(): each sample's coordinates along `axes`
  std::vector<BasinSample> samples;
  std::array<long, kSampleClassCount> counts{};  ///< per SampleClass
  double basin_fraction = 0.0;                   ///< counts[kConverged] / samples
  BasinExtent extent;
  long resumed = 0;   ///< samples read from the checkpoint instead of computed
  long computed = 0;  ///< samples computed by this run
  double wall_seconds = 0.0;
  [[nodiscard]] long count(SampleClass c) const { return counts[static_cast<size_t>(c)]; }
};

/// Builds a Poincaré map; called once per worker thread (a map owns its Simulator).
using PoincareMapFactory = std::function<std::unique_ptr<PoincareMap>()>;

/// A factory of maps of `system` on `section` with `options`.
PoincareMapFactory make_map_factory(std::shared_ptr<const hybrid::HybridSystem> system, Section section,
                                    PoincareOptions options);

/// The sample coordinates along `options.axes` (samples × axes), in sample-index order:
/// deterministic from the options alone (random points use their own uniform conversion of
/// std::mt19937_64 output, (u >> 11)·2⁻⁵³, not the implementation-defined distributions).
/// \throws std::invalid_argument if the options are invalid.
hybrid::Matrix basin_sample_points(const BasinOptions& options);

/// Evaluates the samples `indices` (into basin_sample_points) around the orbit through
/// `orbit_state` (a full state on the section): for each, x0 = from_chart(z) with z = z* except
/// along the axes, then up to `max_steps` map iterations, classified as in SampleClass.
/// Returns the outcomes in the order of `indices`. Uses `options.threads` workers (each its own
/// map from `factory`, chart reference at `orbit_state`), the checkpoint (finished samples are
/// skipped and appended) and `options.on_progress`. `resumed`, if given, receives the number of
/// samples taken from the checkpoint.
/// \throws std::invalid_argument for invalid options, an axis outside the chart, an index out
///   of range, or an orbit state off the section; std::runtime_error for a checkpoint that
///   belongs to another run, is corrupt, or cannot be written.
std::vector<BasinSample> evaluate_basin_samples(const PoincareMapFactory& factory,
                                                const hybrid::Vector& orbit_state,
                                                const BasinOptions& options, const std::vector<long>& indices,
                                                long* resumed = nullptr);

/// Counts, basin fraction and line extent of a complete set of outcomes (one per sample of
/// basin_sample_points, in index order). `orbit_chart` is z*.
BasinResult summarize_basin(const hybrid::Vector& orbit_chart, const BasinOptions& options,
                            std::vector<BasinSample> samples);

/// The basin of attraction of the orbit through `orbit_state` (full state on the section):
/// basin_sample_points + evaluate_basin_samples on all samples + summarize_basin.
BasinResult basin_of_attraction(const PoincareMapFactory& factory, const hybrid::Vector& orbit_state,
                                const BasinOptions& options);

/// The same for a periodic orbit found by find_periodic_orbit (its `state`).
BasinResult basin_of_attraction(const PoincareMapFactory& factory, const PeriodicOrbit& orbit,
                                const BasinOptions& options);

/// z* = the chart coordinates of `orbit_state` in a map whose reference is `orbit_state`.
hybrid::Vector basin_orbit_chart(const PoincareMapFactory& factory, const hybrid::Vector& orbit_state);

/// Writes `result` as CSV: a header `index,<axis names>,class,steps,distance` and one row per
/// sample (coordinates and distance with shortest round-trip precision). `axis_names` default
/// to z<axis>. \throws std::runtime_error if the file cannot be written.
void write_basin_csv(const BasinResult& result, const std::filesystem::path& path,
                     const std::vector<std::string>& axis_names = {});

}  // namespace stride::analysis
