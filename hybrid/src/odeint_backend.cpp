/// \file odeint_backend.cpp
/// The Boost.Odeint back end: Dormand–Prince 5(4) or Rosenbrock 4 dense-output steppers; after
/// every step the guards are compared at the step ends, and crossings are located on the
/// stepper's interpolant with the Illinois variant of regula falsi, to CVODE's tolerance
/// 100·U·(|t| + |h|). Semantics match the CVODE back end (guard.hpp).

#include <Eigen/LU>
#include <algorithm>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <exception>
#include <limits>
#include <optional>
#include <sstream>
#include <vector>

#include "backend.hpp"

namespace stride::hybrid::detail {
namespace {

namespace odeint = boost::numeric::odeint;
using UblasVector = boost::numeric::ublas::vector<double>;
using UblasMatrix = boost::numeric::ublas::matrix<double>;
using StdVector = std::vector<double>;

using DopriDense =
    odeint::dense_output_runge_kutta<odeint::controlled_runge_kutta<odeint::runge_kutta_dopri5<StdVector>>>;
using RosenbrockDense =
    odeint::rosenbrock4_dense_output<odeint::rosenbrock4_controller<odeint::rosenbrock4<double>>>;

constexpr double kUnitRoundoff = std::numeric_limits<double>::epsilon();
constexpr double kHugeDerivative = 1e150;

/// Nodes s ∈ [0, 1] at which a step's interpolant is sampled for storage, and the inverse of
/// their Vandermonde matrix: the quartic through five values. Both steppers' continuous
/// extensions are polynomials of degree ≤ 4 in s, so the stored quartic reproduces them.
constexpr int kStoredNodes = 5;
using NodeMatrix = Eigen::Matrix<double, kStoredNodes, kStoredNodes>;
const NodeMatrix& inverse_vandermonde() {
  static const NodeMatrix inv = [] {
    NodeMatrix v;
    for (int i = 0; i < kStoredNodes; ++i) {
      const double s = static_cast<double>(i) / (kStoredNodes - 1);
      for (int k = 0; k < kStoredNodes; ++k) v(i, k) = std::pow(s, k);
    }
    return NodeMatrix(v.inverse());
  }();
  return inv;
}

class OdeintBackend final : public IntegratorBackend {
 public:
  OdeintBackend(const SimulatorOptions& options, SolverCounters& counters)
      : options_(options), counters_(counters) {
    atol_ = options.atol_vector.size() > 0 ? options.atol_vector.minCoeff() : options.atol;
  }

  void start(int /*mode_index*/, const Mode& mode, double t0, const Vector& x0, double t_stop,
             GuardMonitor& monitor) override {
    mode_ = &mode;
    monitor_ = &monitor;
    n_ = mode.dimension;
    t_stop_ = t_stop;
    t_ = t0;
    step_begin_ = step_end_ = t0;
    state_ = x0;
    rhs_error_.clear();
    guard_failure_ = false;
    resume_pending_ = false;
    reached_stop_ = false;
    steps_in_segment_ = 0;
    ng_ = monitor.size();
    g_lo_.resize(static_cast<size_t>(ng_));
    g_hi_.resize(static_cast<size_t>(ng_));
    g_tmp_.resize(static_cast<size_t>(ng_));
    work_.resize(n_);
    dx_.resize(n_);
    double dt0 =
        options_.initial_step > 0.0 ? options_.initial_step : 1e-6 * std::max(1e-3, std::abs(t_stop - t0));
    if (options_.max_step > 0.0) dt0 = std::min(dt0, options_.max_step);
    const double max_dt = options_.max_step > 0.0 ? options_.max_step : 0.0;
    if (options_.odeint_stepper == OdeintStepper::kDormandPrince5) {
      auto stepper =
          odeint::make_dense_output(atol_, options_.rtol, max_dt, odeint::runge_kutta_dopri5<StdVector>());
      StdVector x(x0.data(), x0.data() + n_);
      rosenbrock_.reset();
      dopri_.emplace(stepper);
      dopri_->initialize(x, t0, dt0);
    } else {
      auto stepper = odeint::make_dense_output(atol_, options_.rtol, max_dt, odeint::rosenbrock4<double>());
      // Autonomized state [x; t] (see RosenbrockSystem).
      UblasVector x(static_cast<size_t>(n_ + 1));
      std::copy(x0.data(), x0.data() + n_, x.begin());
      x[static_cast<size_t>(n_)] = t0;
      dopri_.reset();
      rosenbrock_.emplace(stepper);
      rosenbrock_->initialize(x, t0, dt0);
    }
    if (ng_ > 0 && !monitor_->evaluate(t0, x0, g_lo_.data())) guard_failure_ = true;
    ++counters_.segments;
  }

  StepOutcome step() override {
    if (guard_failure_) return failure(StopReason::kNonFinite, monitor_->error());
    if (resume_pending_) {
      // Scan the rest of the step that held the last root: [root, step end].
      resume_pending_ = false;
      return scan();
    }
    std::pair<double, double> interval;
    rhs_error_.clear();
    try {
      if (dopri_) {
        interval = dopri_->do_step(DopriSystem{this});
      } else {
        interval = rosenbrock_->do_step(std::make_pair(RosenbrockSystem{this}, RosenbrockJacobian{this}));
      }
    } catch (const odeint::step_adjustment_error& e) {
      if (!rhs_error_.empty()) return failure(StopReason::kNonFinite, rhs_error_);
      return failure(StopReason::kSolverFailure,
                     std::string("odeint could not adjust the step: ") + e.what());
    } catch (const odeint::no_progress_error& e) {
      return failure(StopReason::kSolverFailure, std::string("odeint made no progress: ") + e.what());
    }
    if (pending_) return failure(StopReason::kSolverFailure, "a user callback threw inside odeint");
    ++counters_.steps;
    ++steps_in_segment_;
    step_begin_ = interval.first;
    step_end_ = std::min(interval.second, t_stop_);
    reached_stop_ = interval.second >= t_stop_;
    interpolate(step_end_, work_);
    const bool huge = work_.lpNorm<Eigen::Infinity>() > 1e100;
    if (!work_.allFinite() || (huge && !rhs_error_.empty())) {
      return failure(StopReason::kNonFinite,
                     rhs_error_.empty() ? "odeint produced a non-finite state in mode '" + mode_->name + "'"
                                        : rhs_error_);
    }
    const double h = step_end_ - step_begin_;
    if (!reached_stop_ && (!(h > 0.0) || h < 4.0 * kUnitRoundoff * std::abs(step_end_))) {
      std::ostringstream msg;
      msg << "odeint step size underflow (h = " << h << ") in mode '" << mode_->name
          << "' at t = " << step_end_;
      if (!rhs_error_.empty()) return failure(StopReason::kNonFinite, rhs_error_ + " (" + msg.str() + ")");
      return failure(StopReason::kSolverFailure, msg.str());
    }
    if (steps_in_segment_ > options_.max_steps_per_segment) {
      std::ostringstream msg;
      msg << "odeint took more than " << options_.max_steps_per_segment << " steps in mode '" << mode_->name
          << "' (t = " << step_end_ << ")";
      return failure(StopReason::kSolverFailure, msg.str());
    }
    return scan();
  }

  void resume_after_root() override {
    // The guards at the root (post-crossing values) become the left end of the rest of the step.
    step_begin_ = t_;
    if (ng_ > 0 && !monitor_->evaluate(t_, state_, g_lo_.data())) guard_failure_ = true;
    resume_pending_ = true;
  }

  [[nodiscard]] const Vector& state() const override { return state_; }

  void interpolate(double t, VecOut x) override {
    if (dopri_) {
      std_scratch_.resize(static_cast<size_t>(n_));
      dopri_->calc_state(t, std_scratch_);
      x = Eigen::Map<const Vector>(std_scratch_.data(), n_);
    } else {
      ublas_scratch_.resize(static_cast<size_t>(n_ + 1));
      rosenbrock_->calc_state(t, ublas_scratch_);
      x = Eigen::Map<const Vector>(&ublas_scratch_[0], n_);
    }
  }
  [[nodiscard]] double step_begin() const override { return step_begin_; }
  [[nodiscard]] double step_end() const override { return step_end_; }

  /// The quartic through the interpolant at five equally spaced points of the step.
  [[nodiscard]] StepPolynomial step_polynomial(double t_begin, double t_end) override {
    StepPolynomial poly;
    poly.t_begin = t_begin;
    poly.t_end = t_end;
    poly.t_ref = step_begin_;
    const double h = step_end_ - step_begin_;
    Matrix values(n_, kStoredNodes);
    Vector xi(n_);
    for (int i = 0; i < kStoredNodes; ++i) {
      interpolate(step_begin_ + h * i / (kStoredNodes - 1), xi);
      values.col(i) = xi;
    }
    if (!(h > 0.0)) {
      poly.coefficients = values.col(0);
      return poly;
    }
    poly.coefficients = values * inverse_vandermonde().transpose();
    for (int k = 1; k < kStoredNodes; ++k) poly.coefficients.col(k) /= std::pow(h, k);
    return poly;
  }

 private:
  /// Looks for guard crossings over [step_begin_, step_end_] (work_ holds the state at
  /// step_end_) and locates the earliest on the interpolant.
  StepOutcome scan() {
    StepOutcome out;
    interpolate(step_end_, work_);
    if (ng_ > 0) {
      if (!monitor_->evaluate(step_end_, work_, g_hi_.data())) {
        return failure(StopReason::kNonFinite, monitor_->error());
      }
      double t_root = std::numeric_limits<double>::infinity();
      located_.assign(static_cast<size_t>(ng_), std::numeric_limits<double>::infinity());
      for (int i = 0; i < ng_; ++i) {
        if (!monitor_->crossed(i, g_lo_[static_cast<size_t>(i)], g_hi_[static_cast<size_t>(i)])) continue;
        const double ti = locate(i);
        if (!std::isfinite(ti)) return failure(StopReason::kNonFinite, monitor_->error());
        t_root = std::min(t_root, ti);
      }
      if (std::isfinite(t_root)) {
        const double tol = root_tolerance();
        for (int i = 0; i < ng_; ++i) {
          if (located_[static_cast<size_t>(i)] > t_root + tol) continue;
          out.roots.push_back(i);  // bracketed from g_lo_ (negative before a rising crossing)
          out.directions.push_back(g_lo_[static_cast<size_t>(i)] < 0.0 ? Crossing::kRising
                                                                       : Crossing::kFalling);
        }
        interpolate(t_root, work_);
        state_ = work_;
        t_ = t_root;
        out.kind = StepOutcome::Kind::kRoot;
        out.t = t_root;
        return out;
      }
      std::swap(g_lo_, g_hi_);
    }
    state_ = work_;
    t_ = reached_stop_ ? t_stop_ : step_end_;
    out.t = t_;
    out.kind = reached_stop_ ? StepOutcome::Kind::kStop : StepOutcome::Kind::kStep;
    return out;
  }

  StepOutcome failure(StopReason reason, std::string message) {
    StepOutcome out;
    out.kind = StepOutcome::Kind::kFailure;
    out.reason = reason;
    out.message = std::move(message);
    out.t = t_;
    return out;
  }

  [[nodiscard]] double root_tolerance() const {
    return 100.0 * kUnitRoundoff * (std::abs(step_end_) + std::abs(step_end_ - step_begin_));
  }

  /// Illinois-modified regula falsi for guard i on [step_begin, step_end], on the
  /// interpolant; returns the right end of the final bracket (just past the crossing).
  double locate(int i) {
    const auto idx = static_cast<size_t>(i);
    double a = step_begin_;
    double b = step_end_;
    double fa = g_lo_[idx];
    double fb = g_hi_[idx];
    int side = 0;
    const double tol = root_tolerance();
    for (int iter = 0; iter < 200 && b - a > tol; ++iter) {
      double c = b - fb * (b - a) / (fb - fa);
      const double margin = 0.5 * tol;
      if (!(c > a + margin && c < b - margin)) c = 0.5 * (a + b);
      interpolate(c, work_);
      if (!monitor_->evaluate(c, work_, g_tmp_.data())) return std::numeric_limits<double>::quiet_NaN();
      const double fc = g_tmp_[idx];
      const bool root_left = fc == 0.0 || ((fa < 0.0) != (fc < 0.0));
      if (root_left) {
        b = c;
        fb = fc;
        if (side == -1) fa *= 0.5;
        side = -1;
      } else {
        a = c;
        fa = fc;
        if (side == 1) fb *= 0.5;
        side = 1;
      }
    }
    located_[idx] = b;
    return b;
  }

  /// Evaluates the flow. A non-finite derivative (or a callback exception) is recorded and
  /// replaced by huge finite values, so that odeint's error estimate rejects the trial step
  /// and shrinks it — the analogue of CVODE's recoverable error return. Only when the
  /// stepper then fails, or an accepted state is non-finite, does the run stop.
  void eval_rhs(double t, const double* x, double* dx) {
    ++counters_.rhs_evaluations;
    Eigen::Map<const Vector> xm(x, n_);
    Eigen::Map<Vector> dxm(dx, n_);
    try {
      mode_->flow.rhs(t, xm, dxm);
    } catch (...) {
      if (!pending_) pending_ = std::current_exception();
      dxm.setZero();
      return;
    }
    if (!dxm.allFinite()) {
      if (rhs_error_.empty()) {
        std::ostringstream msg;
        msg << "flow of mode '" << mode_->name << "' returned a non-finite derivative at t = " << t;
        rhs_error_ = msg.str();
      }
      for (int i = 0; i < n_; ++i) {
        if (!std::isfinite(dxm[i])) dxm[i] = kHugeDerivative;
      }
    }
  }

  /// ẋ = f(t, x) in odeint's System signature.
  struct DopriSystem {
    OdeintBackend* self;
    void operator()(const StdVector& x, StdVector& dx, double t) const {
      dx.resize(x.size());
      self->eval_rhs(t, x.data(), dx.data());
    }
  };
  /// The Rosenbrock stepper integrates the autonomized system d/dt [x; τ] = [f(τ, x); 1]:
  /// odeint 1.74's rosenbrock4 loses accuracy on non-autonomous flows even with an exact
  /// ∂f/∂t (measured: x' = cos t, rtol 1e-6 gives a 7e-4 error at t = 3.2; autonomized,
  /// below 1e-8), so time enters as a state with ∂f/∂τ in the Jacobian and dfdt = 0.
  struct RosenbrockSystem {
    OdeintBackend* self;
    void operator()(const UblasVector& x, UblasVector& dx, double) const {
      const size_t n = x.size() - 1;
      dx.resize(x.size());
      self->eval_rhs(x[n], &x[0], &dx[0]);
      dx[n] = 1.0;
    }
  };
  /// ∂f/∂x from the flow (or forward differences) and ∂f/∂τ by a forward difference.
  struct RosenbrockJacobian {
    OdeintBackend* self;
    void operator()(const UblasVector& x, UblasMatrix& J, double, UblasVector& dfdt) const {
      self->eval_jacobian(x, J, dfdt);
    }
  };

  void eval_jacobian(const UblasVector& x, UblasMatrix& J, UblasVector& dfdt) {
    const auto n = static_cast<size_t>(n_);
    const double t = x[n];
    Eigen::Map<const Vector> xm(&x[0], n_);
    Vector f0(n_);
    eval_rhs(t, &x[0], f0.data());
    jac_.setZero(n_, n_);
    if (mode_->flow.jacobian) {
      ++counters_.jacobian_evaluations;
      try {
        mode_->flow.jacobian(t, xm, jac_);
      } catch (...) {
        if (!pending_) pending_ = std::current_exception();
      }
    } else {
      Vector xp = xm;
      Vector fp(n_);
      for (int j = 0; j < n_; ++j) {
        const double h = std::sqrt(kUnitRoundoff) * std::max(1.0, std::abs(xm[j]));
        xp[j] = xm[j] + h;
        eval_rhs(t, xp.data(), fp.data());
        jac_.col(j) = (fp - f0) / h;
        xp[j] = xm[j];
      }
    }
    const double ht = std::sqrt(kUnitRoundoff) * std::max(1.0, std::abs(t));
    Vector ft(n_);
    eval_rhs(t + ht, &x[0], ft.data());
    J.resize(n + 1, n + 1);
    for (size_t i = 0; i <= n; ++i) {
      for (size_t j = 0; j <= n; ++j) {
        if (i == n) {
          J(i, j) = 0.0;
        } else if (j == n) {
          J(i, j) = (ft[static_cast<Eigen::Index>(i)] - f0[static_cast<Eigen::Index>(i)]) / ht;
        } else {
          J(i, j) = jac_(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
        }
      }
    }
    dfdt.resize(n + 1);
    for (size_t i = 0; i <= n; ++i) dfdt[i] = 0.0;
  }

  const SimulatorOptions& options_;
  SolverCounters& counters_;
  double atol_ = 1e-10;
  const Mode* mode_ = nullptr;
  GuardMonitor* monitor_ = nullptr;
  int n_ = 0;
  int ng_ = 0;
  double t_ = 0.0;
  double t_stop_ = 0.0;
  double step_begin_ = 0.0;
  double step_end_ = 0.0;
  long steps_in_segment_ = 0;
  bool guard_failure_ = false;
  bool resume_pending_ = false;
  bool reached_stop_ = false;
  std::optional<DopriDense> dopri_;
  std::optional<RosenbrockDense> rosenbrock_;
  Vector state_;
  Vector work_;
  Vector dx_;
  Matrix jac_;
  StdVector std_scratch_;
  UblasVector ublas_scratch_;
  std::vector<double> g_lo_;
  std::vector<double> g_hi_;
  std::vector<double> g_tmp_;
  std::vector<double> located_;
  std::string rhs_error_;
};

}  // namespace

std::unique_ptr<IntegratorBackend> make_odeint_backend(const HybridSystem& /*system*/,
                                                       const SimulatorOptions& options,
                                                       SolverCounters& counters) {
  return std::make_unique<OdeintBackend>(options, counters);
}

}  // namespace stride::hybrid::detail
