#pragma once
/// \file peer_main.hpp
/// The main() of the benchmark programs that also feed a scipy peer (bench/peers/): with
/// `--export-peer FILE [--repeats N]` they write the peer's input and Stride's own timing
/// (export(FILE, N), N default 200); otherwise they run their Google Benchmarks.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>

namespace stride::bench {

template <typename Export>
int peer_main(int argc, char** argv, Export export_peer) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--export-peer") == 0 && i + 1 < argc) {
      int repeats = 200;
      if (i + 3 < argc && std::strcmp(argv[i + 2], "--repeats") == 0)
        repeats = std::max(1, std::atoi(argv[i + 3]));
      return export_peer(argv[i + 1], repeats);
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

}  // namespace stride::bench
