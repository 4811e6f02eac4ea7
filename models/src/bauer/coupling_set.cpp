#include "stride/models/bauer/coupling_set.hpp"

#include <Eigen/LU>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "stride/models/multibody/five_link_biped.hpp"

namespace stride::models::bauer {
namespace {

using Mat5 = Eigen::Matrix<double, 5, 5>;
using Vec5 = Eigen::Matrix<double, 5, 1>;

// Shortest round-trip-ish representation (%g with 6 significant digits: 2250, 0.364, 1).
std::string fmt(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// The passive force of a CouplingSet on the tree coordinates q_tree = H q_B + o.
class TreeCouplingForce final : public control::GeneralizedForce {
 public:
  TreeCouplingForce(CouplingSet set, double clutch_rest)
      : set_(std::move(set)),
        rest_(clutch_rest),
        h_inv_(multibody::FiveLinkBiped::bauer_to_tree_matrix().inverse()),
        offset_(multibody::FiveLinkBiped::bauer_to_tree_offset()) {}

  [[nodiscard]] int num_q() const override { return 5; }
  void evaluate(const control::VectorT<double>& q, const control::VectorT<double>& qd,
                control::VectorT<double>& tau) const override {
    run(q, qd, tau);
  }
  void evaluate(const control::VectorT<hybrid::AutoDiff>& q, const control::VectorT<hybrid::AutoDiff>& qd,
                control::VectorT<hybrid::AutoDiff>& tau) const override {
    run(q, qd, tau);
  }
  [[nodiscard]] double stored_energy(const control::VectorT<double>& q) const override {
    if (q.size() != 5)
      throw std::invalid_argument("tree_coupling_force: stored_energy: expected q of size 5, got " +
                                  std::to_string(q.size()));
    Vec5 qb;
    for (int i = 0; i < 5; ++i) {
      qb(i) = 0.0;
      for (int j = 0; j < 5; ++j) qb(i) += h_inv_(i, j) * (q[j] - offset_(j));
    }
    return set_.stored_energy(qb, rest_);
  }

 private:
  static void check(Eigen::Index nq, Eigen::Index nqd) {
    if (nq != 5 || nqd != 5)
      throw std::invalid_argument("tree_coupling_force: expected q and qd of size 5, got " +
                                  std::to_string(nq) + " and " + std::to_string(nqd));
  }

  template <class S>
  void run(const control::VectorT<S>& q, const control::VectorT<S>& qd, control::VectorT<S>& tau) const {
    check(q.size(), qd.size());
    BauerVector<S> qb, qdb;
    for (int i = 0; i < 5; ++i) {
      qb(i) = S(0.0);
      qdb(i) = S(0.0);
      for (int j = 0; j < 5; ++j) {
        if (h_inv_(i, j) == 0.0) continue;
        qb(i) += h_inv_(i, j) * (q[j] - offset_(j));
        qdb(i) += h_inv_(i, j) * qd[j];
      }
    }
    const BauerVector<S> tb = set_.torque(qb, qdb, rest_);
    tau.resize(5);
    for (int j = 0; j < 5; ++j) {  // τ_tree = H⁻ᵀ τ_B
      tau[j] = S(0.0);
      for (int i = 0; i < 5; ++i)
        if (h_inv_(i, j) != 0.0) tau[j] += h_inv_(i, j) * tb(i);
    }
  }

  CouplingSet set_;
  double rest_;
  Mat5 h_inv_;
  Vec5 offset_;
};

}  // namespace

void ClutchCoupling::validate() const {
  if (!std::isfinite(stiffness) || stiffness < 0.0)
    throw std::invalid_argument("ClutchCoupling: stiffness: expected a finite k >= 0, got " + fmt(stiffness));
  if (!std::isfinite(exponent) || exponent <= 0.0)
    throw std::invalid_argument("ClutchCoupling: exponent: expected a finite nu > 0, got " + fmt(exponent));
}

void CouplingSet::validate() const {
  for (std::size_t n = 0; n < couplings.size(); ++n) {
    try {
      couplings[n].validate();
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("CouplingSet: couplings[" + std::to_string(n) + "]: " + e.what());
    }
  }
  if (clutch) {
    try {
      clutch->validate();
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("CouplingSet: clutch: ") + e.what());
    }
  }
  if (!std::isfinite(joint_damping) || joint_damping < 0.0)
    throw std::invalid_argument("CouplingSet: joint_damping: expected a finite d_J >= 0, got " +
                                fmt(joint_damping));
}

bool CouplingSet::empty() const { return couplings.empty() && !clutch && joint_damping == 0.0; }

double CouplingSet::stored_energy(const Eigen::Matrix<double, 5, 1>& q_bauer, double clutch_rest) const {
  double e = 0.0;
  for (const CouplingParameters& p : couplings) e += coupling_energy(p, q_bauer);
  if (clutch) e += power_law_energy(q_bauer(2), clutch_rest, clutch->stiffness, clutch->exponent);
  return e;
}

std::string CouplingSet::describe() const {
  std::string out;
  auto add = [&out](const std::string& s) {
    if (!out.empty()) out += "; ";
    out += s;
  };
  for (const CouplingParameters& p : couplings) {
    std::string s(coupling_name(p.topology));
    if (coupling_has_resting_angle(p.topology)) s += " φ0=" + fmt(p.resting_angle);
    s += " k=" + fmt(p.stiffness) + " ν=" + fmt(p.exponent);
    if (coupling_has_ratio(p.topology)) s += " i=" + fmt(p.ratio);
    add(s);
  }
  if (clutch) add("lt_ls♯ k=" + fmt(clutch->stiffness) + " ν=" + fmt(clutch->exponent));
  if (joint_damping != 0.0) add("d_J=" + fmt(joint_damping));
  return out.empty() ? std::string("none") : out;
}

std::shared_ptr<const control::GeneralizedForce> tree_coupling_force(const CouplingSet& set,
                                                                     double clutch_rest) {
  set.validate();
  if (!std::isfinite(clutch_rest))
    throw std::invalid_argument("tree_coupling_force: clutch_rest: expected a finite angle, got " +
                                fmt(clutch_rest));
  return std::make_shared<TreeCouplingForce>(set, clutch_rest);
}

}  // namespace stride::models::bauer
