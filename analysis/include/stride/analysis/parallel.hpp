#pragma once
/// \file parallel.hpp
/// The one place where Stride decides how many threads a computation uses and spreads an index
/// range over them: a plain parallel-for (DESIGN.md, "one parallel-for"), with a fixed
/// assignment of indices to workers and the workers' exceptions rethrown on the caller.

#include <functional>
#include <utility>

namespace stride::analysis {

/// The number of worker threads for a request: `requested` itself when positive; for 0, every
/// core (std::thread::hardware_concurrency(), at least 1 when the library cannot tell).
/// \throws std::invalid_argument for a negative request.
int resolve_threads(int requested);

/// A function the calling thread runs at most every `interval_seconds` while parallel_for works
/// (e.g. to report progress): always from the calling thread, never concurrently with itself.
struct ParallelTicker {
  std::function<void()> tick;     ///< empty: none
  double interval_seconds = 0.2;  ///< [s] >= 0
};

namespace detail {
/// The implementation behind the parallel_for templates.
void parallel_for_impl(long count, int threads, const std::function<void(long, int)>& body,
                       const ParallelTicker* ticker);
}  // namespace detail

/// Runs `body(index, worker)` for every index in [0, count) on W = min(resolve_threads(threads),
/// count) workers (nothing when count <= 0). The assignment is fixed, independent of timing:
/// worker w ∈ [0, W) runs the indices w, w + W, w + 2W, ... in increasing order, so per-worker
/// state (one Simulator or PoincareMap per worker) sees the same indices on every run. With
/// W = 1 the body runs on the calling thread; otherwise each worker has its own thread and the
/// caller waits.
///
/// The first exception thrown by a body (or by the ticker) stops every worker after the index
/// it is running; all threads are joined and that exception is rethrown on the caller.
/// \throws std::invalid_argument for negative `threads`.
template <class F>
void parallel_for(long count, int threads, F&& body) {
  detail::parallel_for_impl(
      count, threads, [&body](long index, int worker) { body(index, worker); }, nullptr);
}

/// parallel_for that also runs `ticker.tick` on the calling thread at most every
/// `ticker.interval_seconds` while the indices are being worked on (between two indices when
/// W = 1). Not called after the last index; the caller reports the end itself.
template <class F>
void parallel_for(long count, int threads, F&& body, const ParallelTicker& ticker) {
  detail::parallel_for_impl(
      count, threads, [&body](long index, int worker) { body(index, worker); }, &ticker);
}

}  // namespace stride::analysis
