#include "stride/models/control/io_linearization.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace stride::models::control {

namespace {

std::string sizes(Eigen::Index expected, Eigen::Index got) {
  return "expected " + std::to_string(expected) + ", got " + std::to_string(got);
}

}  // namespace

void OutputMap::validate() const {
  const Eigen::Index m = selection.rows();
  const Eigen::Index n = selection.cols();
  if (m < 1 || n < 1) throw std::invalid_argument("OutputMap: the selection S must not be empty");
  if (offset.size() != m) throw std::invalid_argument("OutputMap: offset size " + sizes(m, offset.size()));
  if (phase_row.size() != n)
    throw std::invalid_argument("OutputMap: phase row size " + sizes(n, phase_row.size()));
  if (!selection.allFinite() || !offset.allFinite() || !phase_row.allFinite() || !std::isfinite(phase_offset))
    throw std::invalid_argument("OutputMap: entries must be finite");
}

PdGains PdGains::second_order(int m, double omega, double zeta) {
  if (m < 1) throw std::invalid_argument("PdGains::second_order: expected m >= 1, got " + std::to_string(m));
  if (!(omega > 0.0) || !(zeta > 0.0))
    throw std::invalid_argument("PdGains::second_order: omega and zeta must be positive");
  PdGains g;
  g.kp = omega * omega * Eigen::MatrixXd::Identity(m, m);
  g.kd = 2.0 * zeta * omega * Eigen::MatrixXd::Identity(m, m);
  return g;
}

IoLinearizingController::IoLinearizingController(const multibody::PlanarTree& tree, OutputMap map,
                                                 Eigen::MatrixXd input_map, BezierCurve reference,
                                                 double theta_plus, double theta_minus, PdGains gains)
    : tree_(tree),
      map_(std::move(map)),
      input_map_(std::move(input_map)),
      reference_(std::move(reference)),
      theta_plus_(theta_plus),
      theta_minus_(theta_minus),
      gains_(std::move(gains)),
      n_(tree.num_q()),
      m_(static_cast<int>(map_.selection.rows())) {
  map_.validate();
  if (map_.selection.cols() != n_)
    throw std::invalid_argument("IoLinearizingController: selection columns " +
                                sizes(n_, map_.selection.cols()));
  if (input_map_.rows() != n_ || input_map_.cols() != m_)
    throw std::invalid_argument("IoLinearizingController: input map B must be " + std::to_string(n_) + " x " +
                                std::to_string(m_) + ", got " + std::to_string(input_map_.rows()) + " x " +
                                std::to_string(input_map_.cols()));
  if (reference_.dimension() != m_)
    throw std::invalid_argument("IoLinearizingController: reference outputs " +
                                sizes(m_, reference_.dimension()));
  if (!std::isfinite(theta_plus_) || !std::isfinite(theta_minus_) || theta_plus_ == theta_minus_)
    throw std::invalid_argument(
        "IoLinearizingController: theta_plus and theta_minus must be finite and differ");
  for (const Eigen::MatrixXd* k : {&gains_.kp, &gains_.kd}) {
    if (k->rows() != m_ || k->cols() != m_)
      throw std::invalid_argument("IoLinearizingController: gain matrices must be " + std::to_string(m_) +
                                  " x " + std::to_string(m_));
  }
  if (m_ == n_ - 1) {
    Eigen::MatrixXd h(n_, n_);
    h << map_.selection, map_.phase_row;
    h_lu_.compute(h);
  }
}

IoWorkspace IoLinearizingController::make_workspace() const {
  IoWorkspace ws;
  ws.tree = tree_.make_workspace();
  ws.mass = Eigen::MatrixXd::Zero(n_, n_);
  ws.bias = Eigen::VectorXd::Zero(n_);
  ws.drift = Eigen::VectorXd::Zero(n_);
  ws.minv_b = Eigen::MatrixXd::Zero(n_, m_);
  ws.phi = Eigen::MatrixXd::Zero(m_, n_);
  ws.decoupling = Eigen::MatrixXd::Zero(m_, m_);
  ws.h = ws.dh = ws.ddh = Eigen::VectorXd::Zero(m_);
  ws.y = ws.ydot = ws.rhs = ws.u = Eigen::VectorXd::Zero(m_);
  ws.mass_lu = Eigen::PartialPivLU<Eigen::MatrixXd>(n_);
  ws.decoupling_lu = Eigen::PartialPivLU<Eigen::MatrixXd>(m_);
  return ws;
}

void IoLinearizingController::check(const Eigen::Ref<const Eigen::VectorXd>& v, const char* what) const {
  if (v.size() != n_)
    throw std::invalid_argument(std::string("IoLinearizingController: ") + what + " size " +
                                sizes(n_, v.size()));
}

double IoLinearizingController::theta(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  check(q, "q");
  return map_.phase_row.dot(q) + map_.phase_offset;
}

void IoLinearizingController::reference_at(double theta, IoWorkspace& ws) const {
  const double ds = 1.0 / (theta_minus_ - theta_plus_);
  reference_.evaluate((theta - theta_plus_) * ds, ws.h, ws.dh, ws.ddh);
  ws.dh *= ds;
  ws.ddh *= ds * ds;
}

void IoLinearizingController::outputs(const Eigen::Ref<const Eigen::VectorXd>& q,
                                      const Eigen::Ref<const Eigen::VectorXd>& qd, IoWorkspace& ws) const {
  check(q, "q");
  check(qd, "qd");
  reference_at(theta(q), ws);
  ws.phi.noalias() = ws.dh * map_.phase_row;
  ws.phi -= map_.selection;
  ws.y = ws.h - map_.offset;
  ws.y.noalias() -= map_.selection * q;
  ws.ydot.noalias() = ws.phi * qd;
}

void IoLinearizingController::evaluate(const Eigen::Ref<const Eigen::VectorXd>& q,
                                       const Eigen::Ref<const Eigen::VectorXd>& qd, IoWorkspace& ws,
                                       Eigen::Ref<Eigen::VectorXd> u, Eigen::Ref<Eigen::VectorXd> qdd) const {
  if (u.size() != m_) throw std::invalid_argument("IoLinearizingController: u size " + sizes(m_, u.size()));
  check(qdd, "qdd");
  outputs(q, qd, ws);
  tree_.mass_matrix(q, ws.tree, ws.mass);
  tree_.coriolis(q, qd, ws.tree, ws.bias);
  tree_.gravity(q, ws.tree, ws.drift);  // G, used as scratch
  ws.bias += ws.drift;
  ws.mass_lu.compute(ws.mass);
  ws.drift.noalias() = ws.mass_lu.solve(ws.bias);
  ws.drift = -ws.drift;                                // −M⁻¹(c + G)
  ws.minv_b.noalias() = ws.mass_lu.solve(input_map_);  // M⁻¹ B
  ws.decoupling.noalias() = ws.phi * ws.minv_b;        // L_gL_f h, eq. (46)
  const double theta_dot = map_.phase_row.dot(qd);
  // −K_P y − K_D ẏ − L_f²h with L_f²h = Φ(−M⁻¹(c+G)) + h_r''(c_θ q̇)².
  ws.rhs.noalias() = -gains_.kp * ws.y;
  ws.rhs.noalias() -= gains_.kd * ws.ydot;
  ws.rhs.noalias() -= ws.phi * ws.drift;
  ws.rhs -= ws.ddh * (theta_dot * theta_dot);
  ws.decoupling_lu.compute(ws.decoupling);
  ws.u.noalias() = ws.decoupling_lu.solve(ws.rhs);
  u = ws.u;
  qdd = ws.drift;
  qdd.noalias() += ws.minv_b * ws.u;
}

void IoLinearizingController::surface_point(double theta, Eigen::Ref<Eigen::VectorXd> q,
                                            Eigen::Ref<Eigen::VectorXd> lambda) const {
  if (m_ != n_ - 1)
    throw std::invalid_argument("IoLinearizingController::surface_point: needs n - 1 outputs, " +
                                sizes(n_ - 1, m_));
  check(q, "q");
  check(lambda, "lambda");
  const double ds = 1.0 / (theta_minus_ - theta_plus_);
  Eigen::VectorXd h(m_), dh(m_), ddh(m_);
  reference_.evaluate((theta - theta_plus_) * ds, h, dh, ddh);
  Eigen::VectorXd rhs(n_);
  rhs << h - map_.offset, theta - map_.phase_offset;
  q = h_lu_.solve(rhs);
  rhs << dh * ds, 1.0;
  lambda = h_lu_.solve(rhs);
}

}  // namespace stride::models::control
