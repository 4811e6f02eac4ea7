// Bauer2016 Table 3 as read from the text copy, and the mapping between coupling parameters β
// and the search coordinates of the structure optimization.
#include <cmath>
#include <stdexcept>

#include "stride/studies/bauer_structure.hpp"
#include "stride/studies/text.hpp"

namespace stride::studies {

using models::bauer::Coupling;
using models::bauer::CouplingParameters;
using models::bauer::CouplingSet;
using P = StructureParameter;

std::string to_string(StructureParameter p) {
  switch (p) {
    case P::kRestingAngle:
      return "phi0";
    case P::kStiffness:
      return "k";
    case P::kExponent:
      return "nu";
    case P::kRatio:
      return "i";
  }
  return "?";
}

double parameter_value(StructureParameter p, const CouplingParameters& b) {
  switch (p) {
    case P::kRestingAngle:
      return b.resting_angle;
    case P::kStiffness:
      return b.stiffness;
    case P::kExponent:
      return b.exponent;
    case P::kRatio:
      return b.ratio;
  }
  return 0;
}

std::string describe_beta(const StructureTopology& t, const CouplingParameters& b,
                          const std::string& separator, const std::string& equals) {
  std::string s;
  for (const StructureParameter p : t.free)
    s += (s.empty() ? "" : separator) + to_string(p) + equals + format_rounded(parameter_value(p, b), 4);
  return s;
}

namespace {

StructureTopology row(std::string id, std::string label, Coupling c, bool nonlinear, std::vector<P> free,
                      double phi0, double k, double nu, double i, double ct, double saving,
                      std::string reading) {
  StructureTopology t;
  t.id = std::move(id);
  t.label = std::move(label);
  t.coupling = c;
  t.nonlinear = nonlinear;
  t.free = std::move(free);
  t.paper.topology = c;
  t.paper.resting_angle = phi0;
  t.paper.stiffness = k;
  t.paper.exponent = nu;
  t.paper.ratio = i;
  t.paper_ct_mean = ct;
  t.paper_saving = saving;
  t.reading = std::move(reading);
  return t;
}

}  // namespace

const std::vector<StructureTopology>& table3_topologies() {
  // Bauer2016 Table 3. Columns φ0 [rad], k [N m/rad^ν], ν, i, c̄_T, Δc̄_T/c̄_T0. The text copy
  // drops cells and shifts the rest left in four rows; each row below is read so that its c̄_T
  // and its saving agree with c̄_T0 = 0.06540 (1 − c̄_T/c̄_T0 within 0.1 %) and with Sec. 4.2.
  static const std::vector<StructureTopology> rows = [] {
    std::vector<StructureTopology> r;
    const std::string as_printed = "as printed (c̄_T and saving consistent with c̄_T0)";
    r.push_back(row("t_lt", "lin. t_lt (trunk-thigh, within each leg)", Coupling::kTrunkThigh, false,
                    {P::kRestingAngle, P::kStiffness}, 3.49, 1090, 1, 1, 0.02617, 0.600, as_printed));
    r.push_back(row("t_ls", "lin. t_ls (trunk-shank, within each leg)", Coupling::kTrunkShank, false,
                    {P::kRestingAngle, P::kStiffness, P::kRatio}, 3.06, 2250, 1, 0.800, 0.04593, 0.298,
                    "printed '3.06, 2250, 1, 0.800, 29.8 %': the 0.800 is i (the c̄_T column is empty); "
                    "c̄_T = 0.04593 from Sec. 4.2 (1 − 0.04593/0.06540 = 29.8 %)"));
    r.push_back(row("lt_ls", "lin. lt_ls (thigh-shank, within each leg)", Coupling::kThighShank, false,
                    {P::kRestingAngle, P::kStiffness}, -0.475, 880, 1, 1, 0.05201, 0.205, as_printed));
    StructureTopology clutch =
        row("lt_ls_clutch", "lin. lt_ls♯ (switchable stance-knee spring with clutch)", Coupling::kThighShank,
            false, {P::kStiffness}, 0, 374, 1, 1, 0.03242, 0.504,
            "as printed; φ0 'N/A': the clutch closes with the spring relaxed (rest = q3 at touchdown)");
    clutch.clutch = true;
    r.push_back(clutch);
    r.push_back(row("lt_lt_lin", "lin. lt_lt (thigh-thigh, between the legs)", Coupling::kThighThigh, false,
                    {P::kStiffness}, 0, 785, 1, 1, 0.01963, 0.700, as_printed));
    r.push_back(row("lt_lt_nlin", "nlin. lt_lt (thigh-thigh, between the legs)", Coupling::kThighThigh, true,
                    {P::kStiffness, P::kExponent}, 0, 2490, 1.93, 1, 0.01756, 0.732, as_printed));
    r.push_back(row("ls_ls_lin", "lin. ls_ls (shank-shank, between the legs)", Coupling::kShankShank, false,
                    {P::kStiffness, P::kRatio}, 0, 2250, 1, 0.364, 0.01302, 0.801,
                    "printed '0, 2250, 1, 0.364, 80.1 %': 0.364 is i; c̄_T = 0.01302 from Secs. 4.2 and 4.5"));
    r.push_back(row("ls_ls_nlin", "nlin. ls_ls (shank-shank, between the legs)", Coupling::kShankShank, true,
                    {P::kStiffness, P::kExponent, P::kRatio}, 0, 2740, 1.10, 0.345, 0.01287, 0.803,
                    "printed '0, 2740, 1.10, 0.345, 80.3 %': 0.345 is i; c̄_T = 0.01287 from Sec. 4.2"));
    r.push_back(row("lt1_ls2_lin", "lin. lt1_ls2 (thigh-shank, between the legs)", Coupling::kThighShankCross,
                    false, {P::kRestingAngle, P::kStiffness, P::kRatio}, -0.183, 1040, 1, 0.678, 0.01527,
                    0.767,
                    "printed with one extra cell: '-0.183, 1040, 1, 0.678, 0.01527, 76.7 %' is φ0, k, ν, i, "
                    "c̄_T, saving"));
    r.push_back(row("lt1_ls2_nlin", "nlin. lt1_ls2 (thigh-shank, between the legs)",
                    Coupling::kThighShankCross, true,
                    {P::kRestingAngle, P::kStiffness, P::kExponent, P::kRatio}, -0.198, 2400, 1.36, 0.818,
                    0.01318, 0.799, "printed with one extra cell, read as the lin. lt1_ls2 row"));
    return r;
  }();
  return rows;
}

const StructureTopology& find_topology(const std::string& id) {
  std::string ids;
  for (const auto& t : table3_topologies()) {
    if (t.id == id) return t;
    ids += (ids.empty() ? "" : ", ") + t.id;
  }
  throw std::invalid_argument("unknown Table 3 topology '" + id + "' (expected one of " + ids + ")");
}

CouplingSet StructureTopology::coupling_set(const CouplingParameters& beta, double joint_damping) const {
  CouplingSet set;
  if (clutch) {
    models::bauer::ClutchCoupling c;
    c.stiffness = beta.stiffness;
    c.exponent = beta.exponent;
    set.clutch = c;
  } else {
    CouplingParameters p = beta;
    p.topology = coupling;
    if (!models::bauer::coupling_has_resting_angle(coupling)) p.resting_angle = 0;
    set.couplings.push_back(p);
  }
  set.joint_damping = joint_damping;
  set.validate();
  return set;
}

CouplingParameters StructureTopology::parameters(const Eigen::VectorXd& x,
                                                 const CouplingParameters& base) const {
  if (x.size() != static_cast<Eigen::Index>(free.size()))
    throw std::invalid_argument("structure topology " + id + ": expected " + std::to_string(free.size()) +
                                " coordinates, got " + std::to_string(x.size()));
  CouplingParameters p = base;
  p.topology = coupling;
  for (std::size_t j = 0; j < free.size(); ++j) {
    const double v = x(static_cast<Eigen::Index>(j));
    switch (free[j]) {
      case P::kRestingAngle:
        p.resting_angle = v;
        break;
      case P::kStiffness:
        p.stiffness = 1000.0 * v;
        break;
      case P::kExponent:
        p.exponent = v;
        break;
      case P::kRatio:
        p.ratio = v;
        break;
    }
  }
  return p;
}

Eigen::VectorXd StructureTopology::coordinates(const CouplingParameters& beta) const {
  Eigen::VectorXd x(static_cast<Eigen::Index>(free.size()));
  for (std::size_t j = 0; j < free.size(); ++j) {
    double v = 0;
    switch (free[j]) {
      case P::kRestingAngle:
        v = beta.resting_angle;
        break;
      case P::kStiffness:
        v = beta.stiffness / 1000.0;
        break;
      case P::kExponent:
        v = beta.exponent;
        break;
      case P::kRatio:
        v = beta.ratio;
        break;
    }
    x(static_cast<Eigen::Index>(j)) = v;
  }
  return x;
}

void StructureTopology::bounds(double neutral_phi0, Eigen::VectorXd& lower, Eigen::VectorXd& upper) const {
  const auto n = static_cast<Eigen::Index>(free.size());
  lower.resize(n);
  upper.resize(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    switch (free[static_cast<std::size_t>(j)]) {
      case P::kRestingAngle:
        lower(j) = neutral_phi0 - 1.0;
        upper(j) = neutral_phi0 + 1.0;
        break;
      case P::kStiffness:
        lower(j) = 0.0;
        upper(j) = 6.0;
        break;
      case P::kExponent:
        lower(j) = 1.0;
        upper(j) = 3.0;
        break;
      case P::kRatio:
        lower(j) = 0.0;
        upper(j) = 1.5;
        break;
    }
  }
}

std::string StructureCase::id() const {
  if (joint_damping == 0.0) return topology;
  char buf[32];
  std::snprintf(buf, sizeof buf, ".dJ%g", joint_damping);
  return topology + buf;
}

}  // namespace stride::studies
