// Issue #9: threads resolved in one place (resolve_threads) and the parallel_for the basins run
// on — every index exactly once, the documented fixed worker assignment, exceptions rethrown.
#include "stride/analysis/parallel.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace stride::testing {
namespace {

using analysis::parallel_for;
using analysis::resolve_threads;

TEST(ResolveThreads, ZeroIsAllCoresPositiveIsItselfNegativeThrows) {
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  EXPECT_EQ(resolve_threads(0), cores);
  EXPECT_GE(resolve_threads(0), 1);
  EXPECT_EQ(resolve_threads(1), 1);
  EXPECT_EQ(resolve_threads(7), 7);
  EXPECT_THROW((void)resolve_threads(-1), std::invalid_argument);
  EXPECT_THROW(parallel_for(10, -2, [](long, int) {}), std::invalid_argument);
}

// Every index in [0, count) runs exactly once, and on worker i mod W with W = min(threads,
// count), in increasing order per worker.
TEST(ParallelFor, CoversEveryIndexOnceWithTheFixedAssignment) {
  for (const long count : {0L, 1L, 2L, 7L, 1000L}) {
    for (const int threads : {1, 2, 3, 8}) {
      const long workers = std::min<long>(threads, count);
      std::vector<std::atomic<int>> hits(static_cast<size_t>(count));
      std::vector<int> worker_of(static_cast<size_t>(count), -1);
      std::vector<std::vector<long>> order(static_cast<size_t>(std::max<long>(workers, 1)));
      std::mutex mutex;
      parallel_for(count, threads, [&](long i, int w) {
        hits[static_cast<size_t>(i)].fetch_add(1);
        worker_of[static_cast<size_t>(i)] = w;  // one writer per index
        const std::lock_guard<std::mutex> lock(mutex);
        order[static_cast<size_t>(w)].push_back(i);
      });
      for (long i = 0; i < count; ++i) {
        EXPECT_EQ(hits[static_cast<size_t>(i)].load(), 1) << "count " << count << " threads " << threads;
        EXPECT_EQ(worker_of[static_cast<size_t>(i)], i % workers) << "index " << i;
      }
      for (const auto& o : order) EXPECT_TRUE(std::is_sorted(o.begin(), o.end()));
    }
  }
}

// Several workers run on distinct threads; one worker runs on the caller.
TEST(ParallelFor, ThreadsUsed) {
  std::set<std::thread::id> ids;
  std::mutex mutex;
  parallel_for(6, 3, [&](long, int) {
    const std::lock_guard<std::mutex> lock(mutex);
    ids.insert(std::this_thread::get_id());
  });
  EXPECT_EQ(ids.size(), 3u);
  EXPECT_EQ(ids.count(std::this_thread::get_id()), 0u);
  ids.clear();
  parallel_for(6, 1, [&](long, int) { ids.insert(std::this_thread::get_id()); });
  EXPECT_EQ(ids, std::set<std::thread::id>{std::this_thread::get_id()});
}

// An exception from a worker reaches the caller (the first one thrown), after every thread
// was joined; the other workers stop early.
TEST(ParallelFor, RethrowsTheWorkersException) {
  for (const int threads : {1, 2, 4}) {
    std::atomic<long> ran{0};
    try {
      parallel_for(1000, threads, [&](long i, int) {
        ran.fetch_add(1);
        if (i == 13) throw std::runtime_error("boom at " + std::to_string(i));
        std::this_thread::sleep_for(std::chrono::microseconds(100));
      });
      ADD_FAILURE() << "no exception, threads " << threads;
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "boom at 13");
    }
    EXPECT_LT(ran.load(), 1000) << "threads " << threads;
  }
}

// The ticker runs on the calling thread only, while work is going on.
TEST(ParallelFor, TickerRunsOnTheCallingThread) {
  for (const int threads : {1, 2}) {
    std::vector<std::thread::id> tickers;
    analysis::ParallelTicker ticker;
    ticker.tick = [&] { tickers.push_back(std::this_thread::get_id()); };
    ticker.interval_seconds = 0.001;
    parallel_for(
        8, threads, [](long, int) { std::this_thread::sleep_for(std::chrono::milliseconds(5)); }, ticker);
    EXPECT_FALSE(tickers.empty()) << "threads " << threads;
    for (const auto& id : tickers) EXPECT_EQ(id, std::this_thread::get_id());
  }
  analysis::ParallelTicker bad;
  bad.tick = [] {};
  bad.interval_seconds = -1.0;
  EXPECT_THROW(parallel_for(
                   3, 1, [](long, int) {}, bad),
               std::invalid_argument);
}

}  // namespace
}  // namespace stride::testing
