#include "stride/analysis/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace stride::analysis {

int resolve_threads(int requested) {
  if (requested < 0) {
    throw std::invalid_argument("threads must be >= 0 (0: all cores), got " + std::to_string(requested));
  }
  if (requested > 0) return requested;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

namespace detail {

void parallel_for_impl(long count, int threads, const std::function<void(long, int)>& body,
                       const ParallelTicker* ticker) {
  const int resolved = resolve_threads(threads);
  if (ticker != nullptr && !(ticker->interval_seconds >= 0.0 && std::isfinite(ticker->interval_seconds))) {
    throw std::invalid_argument("ParallelTicker: interval_seconds must be >= 0 and finite");
  }
  if (count <= 0) return;
  const int workers = static_cast<int>(std::min<long>(resolved, count));
  const bool ticking = ticker != nullptr && static_cast<bool>(ticker->tick);
  const auto interval = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(ticking ? ticker->interval_seconds : 0.0));

  if (workers == 1) {  // on the calling thread
    auto last = std::chrono::steady_clock::now();
    for (long i = 0; i < count; ++i) {
      body(i, 0);
      if (ticking && i + 1 < count && std::chrono::steady_clock::now() - last >= interval) {
        ticker->tick();
        last = std::chrono::steady_clock::now();
      }
    }
    return;
  }

  std::atomic<bool> stop{false};
  std::mutex mutex;
  std::condition_variable finished;
  int running = workers;
  std::exception_ptr error;
  const auto fail = [&](std::exception_ptr e) {
    const std::lock_guard<std::mutex> lock(mutex);
    if (!error) error = std::move(e);
    stop = true;
  };
  const auto worker = [&](int w) {
    try {
      for (long i = w; i < count; i += workers) {
        if (stop.load(std::memory_order_relaxed)) break;
        body(i, w);
      }
    } catch (...) {
      fail(std::current_exception());
    }
    const std::lock_guard<std::mutex> lock(mutex);
    --running;
    finished.notify_all();
  };

  std::vector<std::thread> pool;
  pool.reserve(static_cast<size_t>(workers));
  try {
    for (int w = 0; w < workers; ++w) pool.emplace_back(worker, w);
  } catch (...) {  // could not start a thread: let the started ones finish, then report
    fail(std::current_exception());
    {
      std::unique_lock<std::mutex> lock(mutex);
      running -= workers - static_cast<int>(pool.size());
    }
  }
  {
    std::unique_lock<std::mutex> lock(mutex);
    while (running > 0) {
      if (!ticking) {
        finished.wait(lock, [&] { return running == 0; });
        break;
      }
      // At least 1 ms between ticks: a zero interval must not spin a core the workers need.
      const auto wait = std::max<std::chrono::steady_clock::duration>(interval, std::chrono::milliseconds(1));
      if (finished.wait_for(lock, wait, [&] { return running == 0; })) break;
      lock.unlock();
      try {
        if (!stop.load()) ticker->tick();
      } catch (...) {
        fail(std::current_exception());
      }
      lock.lock();
    }
  }
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace detail
}  // namespace stride::analysis
