#include "structure_command.hpp"

#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "error.hpp"
#include "json.hpp"
#include "mpi_basin.hpp"
#include "structure_result.hpp"
#ifdef STRIDE_WITH_MPI
#include <unistd.h>

#include "mpi_session.hpp"
#endif

namespace stride::cli {
namespace {

using nlohmann::json;

// `git rev-parse HEAD` of the source tree (with "+dirty" when it has changes), or "unknown".
std::string source_commit() {
  const std::string dir = STRIDE_SOURCE_DIR;
  auto run = [](const std::string& cmd) {
    std::string out;
    if (FILE* p = ::popen(cmd.c_str(), "r")) {
      char buf[256];
      while (std::fgets(buf, sizeof buf, p)) out += buf;
      if (::pclose(p) != 0) return std::string();
    }
    while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
    return out;
  };
  const std::string head = run("git -C '" + dir + "' rev-parse HEAD 2>/dev/null");
  if (head.empty()) return "unknown";
  const std::string dirty = run("git -C '" + dir + "' status --porcelain --untracked-files=no 2>/dev/null");
  return dirty.empty() ? head : head + "+dirty";
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

studies::StructureSearchOptions search_options(const StructureArguments& a) {
  studies::StructureSearchOptions o;
  for (const std::string& id : a.cases) o.cases.push_back(parse_structure_case(id));
  if (a.degree) o.degree = *a.degree;
  if (a.n_theta) o.n_theta = *a.n_theta;
  if (a.max_evaluations) o.max_evaluations = *a.max_evaluations;
  if (a.inner_evaluations) o.nlp.max_evaluations = *a.inner_evaluations;
  if (a.mesh_tolerance) o.mesh_tolerance = *a.mesh_tolerance;
  if (a.initial_step) o.initial_step = *a.initial_step;
  if (a.nlopt_cases) {
    o.nlopt_cases.clear();
    for (const std::string& id : *a.nlopt_cases)
      if (id != "none") o.nlopt_cases.push_back(parse_structure_case(id).id());
  }
  if (a.nlopt_method) {
    if (*a.nlopt_method == "sbplx")
      o.nlopt_method = analysis::NloptMethod::kSbplx;
    else if (*a.nlopt_method == "bobyqa")
      o.nlopt_method = analysis::NloptMethod::kBobyqa;
    else
      throw InputError("--nlopt-method must be sbplx or bobyqa, got '" + one_line(*a.nlopt_method) + "'");
  }
  o.threads = a.threads.value_or(0);
  if (a.checkpoint) o.checkpoint = *a.checkpoint;
  try {
    o.validate();
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  return o;
}

void check_writable(const std::filesystem::path& out) {
  const std::filesystem::path dir = out.has_parent_path() ? out.parent_path() : ".";
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    throw InputError("--out " + out.string() + ": directory " + dir.string() + " does not exist");
  const std::filesystem::path probe = dir / (".stride_write_probe_" + std::to_string(::getpid()));
  std::ofstream f(probe);
  if (!f) throw InputError("--out " + out.string() + ": cannot write into " + dir.string());
  f.close();
  std::filesystem::remove(probe, ec);
}

#ifdef STRIDE_WITH_MPI
// Tasks r, r + size, ... on this rank (on `threads` threads), then every rank's results gathered
// on every rank, so that all ranks run the same outer search. An exception on any rank becomes
// an exception on all of them.
studies::StructureTaskRunner mpi_structure_runner(int rank, int size, int threads) {
  const studies::StructureTaskRunner local = studies::thread_task_runner(threads);
  return [=](long n, const std::function<std::vector<double>(long)>& task, const std::vector<double>& cost) {
    // The same assignment on every rank: longest first to the least loaded rank.
    std::vector<double> c = cost;
    c.resize(static_cast<std::size_t>(std::max(0L, n)), 1.0);
    const std::vector<std::vector<long>> share = studies::assign_by_cost(c, size);
    const std::vector<long>& mine = share[static_cast<std::size_t>(rank)];
    std::vector<double> my_cost;
    for (const long i : mine) my_cost.push_back(c[static_cast<std::size_t>(i)]);
    std::string error;
    std::vector<std::vector<double>> results;
    try {
      results = local(
          static_cast<long>(mine.size()), [&](long j) { return task(mine[static_cast<std::size_t>(j)]); },
          my_cost);
    } catch (const std::exception& e) {
      error = e.what();
    }
    std::vector<double> pack{error.empty() ? 1.0 : 0.0};
    for (const auto& r : results) {
      pack.push_back(static_cast<double>(r.size()));
      pack.insert(pack.end(), r.begin(), r.end());
    }
    int length = static_cast<int>(pack.size());
    std::vector<int> lengths(static_cast<std::size_t>(size)), offsets(static_cast<std::size_t>(size), 0);
    MPI_Allgather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, MPI_COMM_WORLD);
    for (int q = 1; q < size; ++q) offsets[q] = offsets[q - 1] + lengths[q - 1];
    std::vector<double> all(static_cast<std::size_t>(offsets.back() + lengths.back()));
    MPI_Allgatherv(pack.data(), length, MPI_DOUBLE, all.data(), lengths.data(), offsets.data(), MPI_DOUBLE,
                   MPI_COMM_WORLD);
    std::vector<std::vector<double>> out(c.size());
    for (int q = 0; q < size; ++q) {
      std::size_t k = static_cast<std::size_t>(offsets[q]);
      if (all[k++] == 0.0)
        throw std::runtime_error(q == rank ? error
                                           : "an inner optimization failed on MPI rank " + std::to_string(q));
      for (const long i : share[static_cast<std::size_t>(q)]) {
        const auto len = static_cast<std::size_t>(all[k++]);
        out[static_cast<std::size_t>(i)].assign(all.begin() + static_cast<long>(k),
                                                all.begin() + static_cast<long>(k + len));
        k += len;
      }
    }
    return out;
  };
}
#endif

int finish(const StructureArguments& a, const studies::StructureSearchOptions& o,
           const studies::StructureSearchResult& r, int ranks, const std::string& commit,
           const std::string& date) {
  StructureProvenance p;
  p.command = a.command_line;
  p.commit = commit;  // taken at the start: the source tree may change while a search runs
  p.date = date;
  p.ranks = ranks;
  p.threads = o.threads;
  p.seconds = r.seconds;
  write_structure_result(a.out, o, r, p);
  std::cout << "stride bauer-structure: " << r.cases.size() << " case(s) in " << format_rounded(r.seconds, 4)
            << " s; wrote " << a.out.string() << "\n";
  for (const auto& c : r.cases)
    std::cout << "  " << c.c.id() << ": c_T mean " << format_rounded(c.pattern.search.value, 5)
              << " (uncoupled " << format_rounded(c.baseline_ct_mean, 5) << "), "
              << c.pattern.search.evaluations << " evaluations, "
              << analysis::to_string(c.pattern.search.status) << "\n";
  return kExitOk;
}

}  // namespace

int command_bauer_structure(const StructureArguments& args) {
  studies::StructureSearchOptions o = search_options(args);
  check_writable(args.out);
  const std::string commit = source_commit(), date = utc_now();
  const bool mpi = launched_by_mpirun();
  if (!mpi) {
    o.progress = [](const std::string& line) { std::cerr << line << "\n" << std::flush; };
    studies::StructureSearchResult r;
    try {
      r = studies::run_structure_search(o);
    } catch (const std::invalid_argument& e) {
      throw InputError(e.what());
    } catch (const std::runtime_error& e) {  // a checkpoint of another search, no feasible seed, I/O
      throw RuntimeFailure(e.what());
    }
    return finish(args, o, r, 1, commit, date);
  }
#ifndef STRIDE_WITH_MPI
  if (!secondary_rank())
    std::cerr << "stride: error: this stride was built without MPI support: run `stride bauer-structure` "
                 "without mpirun, or with --threads N\n";
  return kExitInput;
#else
  const MpiSession session;
  if (!args.threads) o.threads = 1;
  o.runner = mpi_structure_runner(session.rank(), session.size(), o.threads);
  o.checkpoint_writer = session.rank() == 0;
  if (session.rank() == 0)
    o.progress = [](const std::string& line) { std::cerr << line << "\n" << std::flush; };
  studies::StructureSearchResult r;
  int code = kExitOk;
  std::string error;
  try {
    r = studies::run_structure_search(o);
  } catch (const std::invalid_argument& e) {
    code = kExitInput;
    error = e.what();
  } catch (const std::exception& e) {
    code = kExitRuntime;
    error = e.what();
  }
  if (const int c = session.agree(code, error)) return c;
  if (session.rank() == 0) return finish(args, o, r, session.size(), commit, date);
  return kExitOk;
#endif
}

}  // namespace stride::cli
