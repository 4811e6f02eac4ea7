#include "stride/models/multibody/planar_tree.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace stride::models::multibody {
namespace {

using Vec2 = Eigen::Vector2d;

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// R(φ) d.
Vec2 rotate(double c, double s, const Vec2& d) { return {c * d.x() - s * d.y(), s * d.x() + c * d.y()}; }
// R(φ) J d with J the rotation by +90°: ∂(R(φ) d)/∂φ.
Vec2 rotate_perp(double c, double s, const Vec2& d) {
  return {-s * d.x() - c * d.y(), c * d.x() - s * d.y()};
}

std::string where(int i, const PlanarBody& b) {
  return "PlanarTree: body " + std::to_string(i) + (b.name.empty() ? "" : " ('" + b.name + "')");
}

std::string size_message(const char* what, long expected, long got) {
  return std::string("PlanarTree: ") + what + " has wrong size: expected " + std::to_string(expected) +
         ", got " + std::to_string(got);
}

}  // namespace

PlanarTree::PlanarTree(std::vector<PlanarBody> bodies, PlanarBase base, Eigen::Vector2d gravity,
                       Eigen::Vector2d pin)
    : bodies_(std::move(bodies)), base_(base), gravity_(gravity), pin_(pin) {
  if (bodies_.empty()) throw std::invalid_argument("PlanarTree: expected at least 1 body, got 0");
  if (!gravity_.allFinite() || !pin_.allFinite())
    throw std::invalid_argument("PlanarTree: gravity and pin must be finite");
  n_ = static_cast<int>(bodies_.size());
  nb_ = base_ == PlanarBase::kFloating ? 2 : 0;
  nq_ = n_ + nb_;
  for (int i = 0; i < n_; ++i) {
    const PlanarBody& b = bodies_[static_cast<std::size_t>(i)];
    if (b.parent < -1 || b.parent >= i)
      throw std::invalid_argument(where(i, b) + ": parent must be -1 (the base) or an earlier body index < " +
                                  std::to_string(i) + ", got " + std::to_string(b.parent));
    if (!std::isfinite(b.mass) || b.mass <= 0.0)
      throw std::invalid_argument(where(i, b) + ": mass must be positive and finite, got " +
                                  std::to_string(b.mass));
    if (!std::isfinite(b.inertia) || b.inertia < 0.0)
      throw std::invalid_argument(where(i, b) + ": inertia must be non-negative and finite, got " +
                                  std::to_string(b.inertia));
    if (!std::isfinite(b.length) || b.length < 0.0)
      throw std::invalid_argument(where(i, b) + ": length must be non-negative and finite, got " +
                                  std::to_string(b.length));
    if (!std::isfinite(b.com_axial) || !std::isfinite(b.com_normal))
      throw std::invalid_argument(where(i, b) + ": centre-of-mass offsets must be finite");
    total_mass_ += b.mass;
  }
  path_.resize(static_cast<std::size_t>(n_));
  t_ = Matrix::Zero(n_, n_);
  for (int i = 0; i < n_; ++i) {
    std::vector<int> p;
    for (int k = i; k >= 0; k = bodies_[static_cast<std::size_t>(k)].parent) p.insert(p.begin(), k);
    for (int k : p) t_(i, k) = 1.0;
    path_[static_cast<std::size_t>(i)] = std::move(p);
  }
  t_full_ = Matrix::Identity(nq_, nq_);
  t_full_.bottomRightCorner(n_, n_) = t_;

  // Constants of M_φ (see the header): d_ik = (L_k, 0) for a strict ancestor k of i, the
  // centre-of-mass offset for k = i.
  a_ = Matrix::Zero(n_, n_);
  b_ = Matrix::Zero(n_, n_);
  i_ = Matrix::Zero(n_, n_);
  s_ = Eigen::Matrix<double, 2, Eigen::Dynamic>::Zero(2, n_);
  for (int i = 0; i < n_; ++i) {
    const PlanarBody& bi = bodies_[static_cast<std::size_t>(i)];
    const auto& p = path_[static_cast<std::size_t>(i)];
    auto d = [&](int k) -> Vec2 {
      if (k == i) return {bi.com_axial, bi.com_normal};
      return {bodies_[static_cast<std::size_t>(k)].length, 0.0};
    };
    i_(i, i) = bi.inertia;  // rotational energy ½ I_i φ̇_i² is diagonal in absolute angles
    for (int k : p) {
      s_.col(k) += bi.mass * d(k);
      for (int l : p) {
        a_(k, l) += bi.mass * d(k).dot(d(l));
        b_(k, l) += bi.mass * cross(d(k), d(l));
      }
    }
  }
}

const PlanarBody& PlanarTree::body(int i) const {
  check_body(i);
  return bodies_[static_cast<std::size_t>(i)];
}

PlanarTreeWorkspace PlanarTree::make_workspace() const {
  PlanarTreeWorkspace ws;
  ws.phi = Vector::Zero(n_);
  ws.phid = Vector::Zero(n_);
  ws.m_abs = Matrix::Zero(nq_, nq_);
  ws.c_abs = Matrix::Zero(nq_, nq_);
  ws.tmp = Matrix::Zero(nq_, nq_);
  ws.v_abs = Vector::Zero(nq_);
  ws.jac_abs = Matrix::Zero(2, nq_);
  ws.row_abs = Eigen::RowVectorXd::Zero(nq_);
  ws.row_q = Eigen::RowVectorXd::Zero(nq_);
  ws.mass_matrix = Matrix::Zero(nq_, nq_);
  return ws;
}

void PlanarTree::check_q(VecRef q) const {
  if (q.size() != nq_) throw std::invalid_argument(size_message("q", nq_, q.size()));
}

void PlanarTree::check_body(int body) const {
  if (body < 0 || body >= n_)
    throw std::invalid_argument("PlanarTree: body index out of range: expected 0.." + std::to_string(n_ - 1) +
                                ", got " + std::to_string(body));
}

void PlanarTree::check_workspace(const PlanarTreeWorkspace& ws) const {
  if (ws.phi.size() != n_ || ws.m_abs.rows() != nq_ || ws.jac_abs.cols() != nq_ || ws.row_q.size() != nq_)
    throw std::invalid_argument("PlanarTree: workspace not made by this tree's make_workspace()");
}

void PlanarTree::absolute_angles(VecRef q, VecOut phi) const {
  check_q(q);
  if (phi.size() != n_) throw std::invalid_argument(size_message("phi", n_, phi.size()));
  phi.noalias() = t_ * q.tail(n_);
}

Eigen::Vector2d PlanarTree::prepare(VecRef q, PlanarTreeWorkspace& ws) const {
  check_q(q);
  check_workspace(ws);
  ws.phi.noalias() = t_ * q.tail(n_);
  return nb_ == 2 ? Vec2(q(0), q(1)) : pin_;
}

void PlanarTree::to_abs_velocity(VecRef qd, PlanarTreeWorkspace& ws) const {
  if (qd.size() != nq_) throw std::invalid_argument(size_message("qd", nq_, qd.size()));
  ws.phid.noalias() = t_ * qd.tail(n_);
  ws.v_abs.head(nb_) = qd.head(nb_);
  ws.v_abs.tail(n_) = ws.phid;
}

void PlanarTree::from_abs_matrix(PlanarTreeWorkspace& ws, MatOut out, const Matrix& abs) const {
  if (out.rows() != nq_ || out.cols() != nq_)
    throw std::invalid_argument("PlanarTree: output matrix has wrong size: expected " + std::to_string(nq_) +
                                "x" + std::to_string(nq_) + ", got " + std::to_string(out.rows()) + "x" +
                                std::to_string(out.cols()));
  ws.tmp.noalias() = abs * t_full_;
  out.noalias() = t_full_.transpose() * ws.tmp;
}

double PlanarTree::g_entry(int k, int l, const PlanarTreeWorkspace& ws) const {
  const double delta = ws.phi(l) - ws.phi(k);
  return -a_(k, l) * std::sin(delta) - b_(k, l) * std::cos(delta);
}

void PlanarTree::mass_matrix(VecRef q, PlanarTreeWorkspace& ws, MatOut m) const {
  prepare(q, ws);
  Matrix& ma = ws.m_abs;
  for (int k = 0; k < n_; ++k) {
    for (int l = k; l < n_; ++l) {
      const double delta = ws.phi(l) - ws.phi(k);
      const double v = a_(k, l) * std::cos(delta) - b_(k, l) * std::sin(delta) + i_(k, l);
      ma(nb_ + k, nb_ + l) = v;
      ma(nb_ + l, nb_ + k) = v;
    }
  }
  if (nb_ == 2) {
    ma.topLeftCorner(2, 2) = total_mass_ * Eigen::Matrix2d::Identity();
    for (int k = 0; k < n_; ++k) {
      const Vec2 h = rotate_perp(std::cos(ws.phi(k)), std::sin(ws.phi(k)), s_.col(k));
      ma.block(0, 2 + k, 2, 1) = h;
      ma.block(2 + k, 0, 1, 2) = h.transpose();
    }
  }
  from_abs_matrix(ws, m, ma);
}

void PlanarTree::mass_matrix_derivative(VecRef q, int j, PlanarTreeWorkspace& ws, MatOut dm) const {
  if (j < 0 || j >= nq_)
    throw std::invalid_argument("PlanarTree: coordinate index out of range: expected 0.." +
                                std::to_string(nq_ - 1) + ", got " + std::to_string(j));
  prepare(q, ws);
  Matrix& d = ws.c_abs;
  d.setZero();
  if (j >= nb_) {
    const int col = j - nb_;
    // φ_i depends on q_j for every body i below joint j (T(i, col) = 1); ∂M_φ/∂φ_i has entries
    // only in row and column i: ∂M_il/∂φ_i = −g_il, and ∂M_pi/∂φ_i = −R(φ_i) s_i.
    for (int i = 0; i < n_; ++i) {
      if (t_(i, col) == 0.0) continue;
      for (int l = 0; l < n_; ++l) {
        if (l == i) continue;
        const double v = -g_entry(i, l, ws);
        d(nb_ + i, nb_ + l) += v;
        d(nb_ + l, nb_ + i) += v;
      }
      if (nb_ == 2) {
        const Vec2 hp = -rotate(std::cos(ws.phi(i)), std::sin(ws.phi(i)), s_.col(i));
        d.block(0, 2 + i, 2, 1) += hp;
        d.block(2 + i, 0, 1, 2) += hp.transpose();
      }
    }
  }
  from_abs_matrix(ws, dm, d);
}

void PlanarTree::coriolis_matrix(VecRef q, VecRef qd, PlanarTreeWorkspace& ws, MatOut c) const {
  prepare(q, ws);
  to_abs_velocity(qd, ws);
  Matrix& ca = ws.c_abs;
  ca.setZero();
  // Christoffel symbols in absolute coordinates: C_φ[k,j] = g_kj φ̇_j (header comment).
  for (int k = 0; k < n_; ++k)
    for (int j = 0; j < n_; ++j)
      if (j != k) ca(nb_ + k, nb_ + j) = g_entry(k, j, ws) * ws.phid(j);
  if (nb_ == 2) {
    // C_pk = ∂M_pk/∂φ_k φ̇_k with ∂(R(φ_k) J s_k)/∂φ_k = −R(φ_k) s_k; C_kp = 0, C_pp = 0.
    for (int k = 0; k < n_; ++k) {
      const Vec2 hp = -rotate(std::cos(ws.phi(k)), std::sin(ws.phi(k)), s_.col(k));
      ca.block(0, 2 + k, 2, 1) = hp * ws.phid(k);
    }
  }
  from_abs_matrix(ws, c, ca);
}

void PlanarTree::coriolis(VecRef q, VecRef qd, PlanarTreeWorkspace& ws, VecOut c) const {
  if (c.size() != nq_) throw std::invalid_argument(size_message("c", nq_, c.size()));
  prepare(q, ws);
  to_abs_velocity(qd, ws);
  // c_φ[k] = Σ_l g_kl φ̇_l²; c_p = −Σ_k R(φ_k) s_k φ̇_k²; then c = T_fullᵀ c_abs.
  auto ca = ws.tmp.col(0);
  ca.setZero();
  for (int k = 0; k < n_; ++k) {
    double sum = 0.0;
    for (int l = 0; l < n_; ++l)
      if (l != k) sum += g_entry(k, l, ws) * ws.phid(l) * ws.phid(l);
    ca(nb_ + k) = sum;
  }
  if (nb_ == 2) {
    for (int k = 0; k < n_; ++k)
      ca.head(2) -= rotate(std::cos(ws.phi(k)), std::sin(ws.phi(k)), s_.col(k)) * (ws.phid(k) * ws.phid(k));
  }
  c.noalias() = t_full_.transpose() * ca;
}

void PlanarTree::gravity(VecRef q, PlanarTreeWorkspace& ws, VecOut g) const {
  if (g.size() != nq_) throw std::invalid_argument(size_message("g", nq_, g.size()));
  prepare(q, ws);
  // V = −g·(M p + Σ_k R(φ_k) s_k): ∂V/∂p = −M g, ∂V/∂φ_k = −g·(R(φ_k) J s_k).
  Vector& ga = ws.v_abs;
  if (nb_ == 2) ga.head(2) = -total_mass_ * gravity_;
  for (int k = 0; k < n_; ++k)
    ga(nb_ + k) = -gravity_.dot(rotate_perp(std::cos(ws.phi(k)), std::sin(ws.phi(k)), s_.col(k)));
  g.noalias() = t_full_.transpose() * ga;
}

Eigen::Vector2d PlanarTree::point_abs(int body, const Eigen::Vector2d& local, const Eigen::Vector2d& base,
                                      PlanarTreeWorkspace& ws) const {
  ws.jac_abs.setZero();
  if (nb_ == 2) ws.jac_abs.leftCols(2).setIdentity();
  Vec2 r = base;
  for (int k : path_[static_cast<std::size_t>(body)]) {
    const Vec2 d = k == body ? local : Vec2(bodies_[static_cast<std::size_t>(k)].length, 0.0);
    const double c = std::cos(ws.phi(k));
    const double s = std::sin(ws.phi(k));
    r += rotate(c, s, d);
    ws.jac_abs.col(nb_ + k) = rotate_perp(c, s, d);
  }
  return r;
}

Eigen::Vector2d PlanarTree::point_position(VecRef q, int body, const Eigen::Vector2d& local,
                                           PlanarTreeWorkspace& ws) const {
  check_body(body);
  const Vec2 base = prepare(q, ws);
  return point_abs(body, local, base, ws);
}

void PlanarTree::point_jacobian(VecRef q, int body, const Eigen::Vector2d& local, PlanarTreeWorkspace& ws,
                                PointJacobianOut jac) const {
  check_body(body);
  if (jac.rows() != 2 || jac.cols() != nq_)
    throw std::invalid_argument("PlanarTree: Jacobian has wrong size: expected 2x" + std::to_string(nq_) +
                                ", got " + std::to_string(jac.rows()) + "x" + std::to_string(jac.cols()));
  const Vec2 base = prepare(q, ws);
  point_abs(body, local, base, ws);
  jac.noalias() = ws.jac_abs * t_full_;
}

void PlanarTree::point_jacobian_derivative(VecRef q, int body, const Eigen::Vector2d& local, int j,
                                           PlanarTreeWorkspace& ws, PointJacobianOut djac) const {
  check_body(body);
  if (j < 0 || j >= nq_)
    throw std::invalid_argument("PlanarTree: coordinate index out of range: expected 0.." +
                                std::to_string(nq_ - 1) + ", got " + std::to_string(j));
  if (djac.rows() != 2 || djac.cols() != nq_)
    throw std::invalid_argument("PlanarTree: Jacobian has wrong size: expected 2x" + std::to_string(nq_) +
                                ", got " + std::to_string(djac.rows()) + "x" + std::to_string(djac.cols()));
  prepare(q, ws);
  ws.jac_abs.setZero();
  if (j >= nb_) {
    // Column k of the absolute Jacobian is R(φ_k) J d_k; only its own angle moves it:
    // ∂/∂φ_k = −R(φ_k) d_k.
    for (int k : path_[static_cast<std::size_t>(body)]) {
      if (t_(k, j - nb_) == 0.0) continue;
      const Vec2 d = k == body ? local : Vec2(bodies_[static_cast<std::size_t>(k)].length, 0.0);
      ws.jac_abs.col(nb_ + k) = -rotate(std::cos(ws.phi(k)), std::sin(ws.phi(k)), d);
    }
  }
  djac.noalias() = ws.jac_abs * t_full_;
}

Eigen::Vector2d PlanarTree::point_velocity(VecRef q, VecRef qd, int body, const Eigen::Vector2d& local,
                                           PlanarTreeWorkspace& ws) const {
  check_body(body);
  const Vec2 base = prepare(q, ws);
  to_abs_velocity(qd, ws);
  point_abs(body, local, base, ws);
  return ws.jac_abs * ws.v_abs;
}

Eigen::Vector2d PlanarTree::distal_position(VecRef q, int body, PlanarTreeWorkspace& ws) const {
  check_body(body);
  return point_position(q, body, Vec2(bodies_[static_cast<std::size_t>(body)].length, 0.0), ws);
}

Eigen::Vector2d PlanarTree::com_position(VecRef q, PlanarTreeWorkspace& ws) const {
  const Vec2 base = prepare(q, ws);
  Vec2 r = total_mass_ * base;
  for (int k = 0; k < n_; ++k) r += rotate(std::cos(ws.phi(k)), std::sin(ws.phi(k)), s_.col(k));
  return r / total_mass_;
}

void PlanarTree::com_jacobian(VecRef q, PlanarTreeWorkspace& ws, PointJacobianOut jac) const {
  if (jac.rows() != 2 || jac.cols() != nq_)
    throw std::invalid_argument("PlanarTree: Jacobian has wrong size: expected 2x" + std::to_string(nq_) +
                                ", got " + std::to_string(jac.rows()) + "x" + std::to_string(jac.cols()));
  prepare(q, ws);
  ws.jac_abs.setZero();
  if (nb_ == 2) ws.jac_abs.leftCols(2).setIdentity();
  for (int k = 0; k < n_; ++k)
    ws.jac_abs.col(nb_ + k) = rotate_perp(std::cos(ws.phi(k)), std::sin(ws.phi(k)), s_.col(k)) / total_mass_;
  jac.noalias() = ws.jac_abs * t_full_;
}

double PlanarTree::kinetic_energy(VecRef q, VecRef qd, PlanarTreeWorkspace& ws) const {
  if (qd.size() != nq_) throw std::invalid_argument(size_message("qd", nq_, qd.size()));
  mass_matrix(q, ws, ws.mass_matrix);
  ws.v_abs.noalias() = ws.mass_matrix * qd;
  return 0.5 * qd.dot(ws.v_abs);
}

double PlanarTree::potential_energy(VecRef q, PlanarTreeWorkspace& ws) const {
  return -total_mass_ * gravity_.dot(com_position(q, ws));
}

void PlanarTree::angular_momentum_row(VecRef q, const Eigen::Vector2d& point, PlanarTreeWorkspace& ws,
                                      Eigen::Ref<Eigen::RowVectorXd> row) const {
  if (row.size() != nq_) throw std::invalid_argument(size_message("row", nq_, row.size()));
  const Vec2 base = prepare(q, ws);
  ws.row_abs.setZero();
  for (int i = 0; i < n_; ++i) {
    const PlanarBody& bi = bodies_[static_cast<std::size_t>(i)];
    // ws.jac_abs: the centre of mass of body i, w.r.t. [base, φ].
    const Vec2 rel = point_abs(i, Vec2(bi.com_axial, bi.com_normal), base, ws) - point;
    // m (r − P) × (J q̇) = Σ_col m (r − P) × J_col q̇_col, plus I_i φ̇_i.
    for (int col = 0; col < nq_; ++col)
      ws.row_abs(col) += bi.mass * cross(rel, Vec2(ws.jac_abs(0, col), ws.jac_abs(1, col)));
    ws.row_abs(nb_ + i) += bi.inertia;
  }
  row.noalias() = ws.row_abs * t_full_;
}

double PlanarTree::angular_momentum(VecRef q, VecRef qd, const Eigen::Vector2d& point,
                                    PlanarTreeWorkspace& ws) const {
  if (qd.size() != nq_) throw std::invalid_argument(size_message("qd", nq_, qd.size()));
  angular_momentum_row(q, point, ws, ws.row_q);
  return ws.row_q.dot(qd);
}

}  // namespace stride::models::multibody
