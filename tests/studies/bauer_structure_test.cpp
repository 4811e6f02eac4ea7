// The structure search of Bauer2016 Sec. 3.2 on a small problem (n_α = 6, n_θ = 101, two speeds):
// the Table 3 reading, determinism across workers, and a resumed search equal to an
// uninterrupted one.
#include "stride/studies/bauer_structure.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace stride::studies {
namespace {

namespace fs = std::filesystem;

TEST(Table3, RowsAreConsistentWithTheUncoupledCostAndTheStatedSavings) {
  // Every row as read: 1 − c̄_T / 0.06540 equals the stated saving to 0.1 % (Bauer2016 Table 3,
  // Sec. 4.2 savings 60.0 / 29.8 / 20.5 / 50.4 / 70.0 / 73.2 / 80.1 / 80.3 / 76.7 / 79.9 %).
  const auto& rows = table3_topologies();
  ASSERT_EQ(rows.size(), 10u);
  const double stated[] = {0.600, 0.298, 0.205, 0.504, 0.700, 0.732, 0.801, 0.803, 0.767, 0.799};
  for (std::size_t k = 0; k < rows.size(); ++k) {
    EXPECT_NEAR(1.0 - rows[k].paper_ct_mean / kTable3UncoupledCt, rows[k].paper_saving, 1e-3) << rows[k].id;
    EXPECT_DOUBLE_EQ(rows[k].paper_saving, stated[k]) << rows[k].id;
    EXPECT_NO_THROW(rows[k].coupling_set(rows[k].paper, 8.0).validate()) << rows[k].id;
    // Coordinates round-trip.
    const Eigen::VectorXd x = rows[k].coordinates(rows[k].paper);
    const auto back = rows[k].parameters(x, rows[k].paper);
    EXPECT_DOUBLE_EQ(back.stiffness, rows[k].paper.stiffness);
    EXPECT_DOUBLE_EQ(back.ratio, rows[k].paper.ratio);
  }
  EXPECT_EQ(find_topology("ls_ls_nlin").free.size(), 3u);
  EXPECT_TRUE(
      find_topology("lt_ls_clutch").coupling_set(find_topology("lt_ls_clutch").paper).clutch.has_value());
  EXPECT_THROW(find_topology("ls_ls"), std::invalid_argument);
}

TEST(Table3, ShankCouplingsWithoutKneeRatioAreTheThighCoupling) {
  // Bauer2016 eqs. (82)-(84): with i = 0, ls_ls is lt_lt exactly, and lt1_ls2 with φ0 = 0 is two
  // springs on ±(q2 − q1), i.e. lt_lt with twice the stiffness (the Sec. 4.2 argument).
  using models::bauer::Coupling;
  using models::bauer::CouplingParameters;
  const CouplingParameters thighs{Coupling::kThighThigh, 800.0, 1.0, 0.0, 1.0};
  const CouplingParameters shanks{Coupling::kShankShank, 800.0, 1.0, 0.0, 0.0};
  const CouplingParameters cross{Coupling::kThighShankCross, 400.0, 1.0, 0.0, 0.0};
  for (int k = 0; k < 5; ++k) {
    const models::bauer::BauerVector<double> q = models::bauer::BauerVector<double>::Random();
    const auto t = models::bauer::coupling_torque(thighs, q);
    EXPECT_LT((models::bauer::coupling_torque(shanks, q) - t).norm(), 1e-12 * (1 + t.norm()));
    EXPECT_LT((models::bauer::coupling_torque(cross, q) - t).norm(), 1e-12 * (1 + t.norm()));
  }
}

StructureSearchOptions small(const fs::path& checkpoint = {}) {
  StructureSearchOptions o;
  o.cases = {{"lt_lt_lin", 0.0}};
  o.speeds = {0.9, 1.1};
  o.degree = 6;
  o.n_theta = 101;
  o.nlp.max_evaluations = 100;
  o.initial_step = 0.4;
  o.mesh_tolerance = 0.1;
  o.max_evaluations = 12;
  o.nlopt_cases = {};
  o.checkpoint = checkpoint;
  o.threads = 1;
  return o;
}

void expect_same(const StructureSearchResult& a, const StructureSearchResult& b) {
  ASSERT_EQ(a.cases.size(), b.cases.size());
  const auto& x = a.cases[0].pattern;
  const auto& y = b.cases[0].pattern;
  EXPECT_EQ(x.search.x, y.search.x);
  EXPECT_EQ(x.search.value, y.search.value);  // bit for bit
  EXPECT_EQ(x.search.evaluations, y.search.evaluations);
  ASSERT_EQ(x.search.history.size(), y.search.history.size());
  for (std::size_t k = 0; k < x.search.history.size(); ++k)
    EXPECT_EQ(x.search.history[k].value, y.search.history[k].value);
}

TEST(StructureSearch, IsIdenticalForOneAndTwoWorkersAndResumesAfterAKill) {
  const fs::path dir = fs::temp_directory_path() / "stride_structure_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto one = run_structure_search(small(dir / "a.ckpt"));
  ASSERT_EQ(one.cases.size(), 1u);
  const auto& r = one.cases[0];
  EXPECT_GT(r.pattern.search.evaluations, 3);
  EXPECT_TRUE(std::isfinite(r.pattern.search.value));
  EXPECT_TRUE(std::isfinite(r.baseline_ct_mean));
  // The spring helps: c̄_T at the optimum is below the uncoupled robot's (start k = 500 N m/rad).
  EXPECT_LT(r.pattern.search.value, r.baseline_ct_mean);
  EXPECT_EQ(r.resumed, 0);

  StructureSearchOptions two = small();
  two.threads = 2;
  expect_same(one, run_structure_search(two));

  // A kill after a few evaluations: keep the header and 3 records and half of the 4th line.
  std::ifstream in(dir / "a.ckpt");
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_GE(lines.size(), 6u);
  {
    std::ofstream out(dir / "b.ckpt");
    for (int k = 0; k < 4; ++k) out << lines[static_cast<std::size_t>(k)] << '\n';
    out << lines[4].substr(0, lines[4].size() / 2);
  }
  const auto resumed = run_structure_search(small(dir / "b.ckpt"));
  EXPECT_EQ(resumed.cases[0].resumed, 3);
  expect_same(one, resumed);
  // The resumed file is complete again: a third run takes every evaluation from it.
  const auto again = run_structure_search(small(dir / "b.ckpt"));
  EXPECT_EQ(again.cases[0].resumed, again.cases[0].pattern.search.evaluations);
  expect_same(one, again);

  // An edited record is refused (its checksum), naming the line.
  {
    std::ofstream out(dir / "c.ckpt");
    out << lines[0] << '\n' << lines[1] << '\n';
    std::string edited = lines[2];
    edited[edited.size() - 3] = edited[edited.size() - 3] == '1' ? '2' : '1';
    out << edited << '\n';
  }
  try {
    run_structure_search(small(dir / "c.ckpt"));
    ADD_FAILURE() << "an edited checkpoint was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
  }
  // Another search's checkpoint (other resolution) is refused.
  StructureSearchOptions other = small(dir / "a.ckpt");
  other.n_theta = 61;
  EXPECT_THROW(run_structure_search(other), std::runtime_error);
  fs::remove_all(dir);
}

TEST(StructureSearch, RejectsBadOptions) {
  StructureSearchOptions o = small();
  o.cases = {{"no_such", 0.0}};
  EXPECT_THROW(run_structure_search(o), std::invalid_argument);
  o = small();
  o.cases[0].joint_damping = -1;
  EXPECT_THROW(run_structure_search(o), std::invalid_argument);
  o = small();
  o.speeds = {1.1, 0.9};
  EXPECT_THROW(run_structure_search(o), std::invalid_argument);
  o = small();
  o.mesh_tolerance = 0;
  EXPECT_THROW(run_structure_search(o), std::invalid_argument);
}

}  // namespace
}  // namespace stride::studies
