/// \file cvode_backend.cpp
/// The SUNDIALS CVODE back end: one CVODE memory per mode (created on first use, then
/// CVodeReInit), root finding through CVodeRootInit, one-step mode so that every internal
/// step's Nordsieck polynomial can be stored as dense output.

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_band.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <cmath>
#include <cstdlib>
#include <exception>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "backend.hpp"

namespace stride::hybrid::detail {
namespace {

/// RAII owner of a SUNContext.
class SunContext {
 public:
  SunContext() {
    if (SUNContext_Create(nullptr, &ctx_) != 0) throw std::runtime_error("SUNContext_Create failed");
  }
  ~SunContext() { SUNContext_Free(&ctx_); }
  SunContext(const SunContext&) = delete;
  SunContext& operator=(const SunContext&) = delete;
  [[nodiscard]] SUNContext get() const { return ctx_; }

 private:
  SUNContext ctx_ = nullptr;
};

/// RAII owner of the CVODE memory of one mode and everything attached to it.
struct CvodeMode {
  void* mem = nullptr;
  N_Vector y = nullptr;
  N_Vector work = nullptr;
  N_Vector atol = nullptr;
  SUNMatrix matrix = nullptr;
  SUNLinearSolver linear_solver = nullptr;
  SUNNonlinearSolver nonlinear_solver = nullptr;
  std::vector<int> directions;
  std::vector<int> roots_found;
  Matrix dense_scratch;
  SparseMatrix sparse_scratch;
  SparseMatrix sparse_with_diagonal;
  SparseMatrix zero_diagonal;  ///< explicit zeros on the diagonal

  CvodeMode() = default;
  CvodeMode(const CvodeMode&) = delete;
  CvodeMode& operator=(const CvodeMode&) = delete;
  ~CvodeMode() {
    if (mem != nullptr) CVodeFree(&mem);
    if (linear_solver != nullptr) SUNLinSolFree(linear_solver);
    if (nonlinear_solver != nullptr) SUNNonlinSolFree(nonlinear_solver);
    if (matrix != nullptr) SUNMatDestroy(matrix);
    if (atol != nullptr) N_VDestroy(atol);
    if (work != nullptr) N_VDestroy(work);
    if (y != nullptr) N_VDestroy(y);
  }
};

std::string flag_name(int flag) {
  char* name = CVodeGetReturnFlagName(flag);
  std::string out = name != nullptr ? name : "unknown";
  std::free(name);
  return out;
}

class CvodeBackend final : public IntegratorBackend {
 public:
  CvodeBackend(const HybridSystem& system, const SimulatorOptions& options, SolverCounters& counters)
      : system_(system),
        options_(options),
        counters_(counters),
        modes_(static_cast<size_t>(system.num_modes())) {}

  void start(int mode_index, const Mode& mode, double t0, const Vector& x0, double t_stop,
             GuardMonitor& monitor) override {
    mode_ = &mode;
    monitor_ = &monitor;
    n_ = mode.dimension;
    auto& slot = modes_[static_cast<size_t>(mode_index)];
    if (!slot) {
      slot = create(mode, t0, x0);
    } else {
      copy_in(x0, slot->y);
      check(CVodeReInit(slot->mem, t0, slot->y), "CVodeReInit");
    }
    current_ = slot.get();
    check(CVodeSetStopTime(current_->mem, t_stop), "CVodeSetStopTime");
    if (!mode.guards.empty()) {
      check(CVodeSetRootDirection(current_->mem, current_->directions.data()), "CVodeSetRootDirection");
    }
    state_ = x0;
    t_ = t0;
    t_stop_ = t_stop;
    step_begin_ = t0;
    step_end_ = t0;
    rhs_error_.clear();
    last_error_.clear();
    ++counters_.segments;
  }

  StepOutcome step() override {
    StepOutcome out;
    realtype t = t_;
    rhs_error_.clear();
    const int flag = CVode(current_->mem, t_stop_, current_->y, &t, CV_ONE_STEP);
    realtype tcur = 0.0;
    realtype hu = 0.0;
    CVodeGetCurrentTime(current_->mem, &tcur);
    CVodeGetLastStep(current_->mem, &hu);
    const bool new_step = tcur != step_end_;  // not the rest of a step after a root return
    step_begin_ = tcur - hu;
    step_end_ = tcur;
    t_ = t;
    copy_out(current_->y, state_);
    out.t = t;
    if (pending_) {
      out.kind = StepOutcome::Kind::kFailure;
      out.message = "a user callback threw inside CVODE";
      return out;
    }
    if (flag >= 0 && new_step) ++counters_.steps;
    // CVODE only warns when t + h == t; a step this small means the flow cannot be
    // integrated further (singularity, NaN region): stop instead of creeping on for
    // max_steps_per_segment steps.
    if (flag == CV_SUCCESS && hu < 4.0 * std::numeric_limits<double>::epsilon() * std::abs(tcur)) {
      std::ostringstream msg;
      msg << "CVODE step size underflow (h = " << hu << ") in mode '" << mode_->name << "' at t = " << tcur;
      out.kind = StepOutcome::Kind::kFailure;
      out.reason = rhs_error_.empty() ? StopReason::kSolverFailure : StopReason::kNonFinite;
      out.message = rhs_error_.empty() ? msg.str() : rhs_error_ + " (" + msg.str() + ")";
      return out;
    }
    switch (flag) {
      case CV_SUCCESS:
        out.kind = StepOutcome::Kind::kStep;
        return out;
      case CV_TSTOP_RETURN:
        out.kind = StepOutcome::Kind::kStop;
        return out;
      case CV_ROOT_RETURN: {
        out.kind = StepOutcome::Kind::kRoot;
        CVodeGetRootInfo(current_->mem, current_->roots_found.data());
        for (int i = 0; i < static_cast<int>(current_->roots_found.size()); ++i) {
          const int found = current_->roots_found[static_cast<size_t>(i)];
          if (found == 0) continue;
          out.roots.push_back(i);  // CVODE: +1 for an increasing g, -1 for a decreasing one
          out.directions.push_back(found > 0 ? Crossing::kRising : Crossing::kFalling);
        }
        return out;
      }
      default:
        break;
    }
    out.kind = StepOutcome::Kind::kFailure;
    std::ostringstream msg;
    if (flag == CV_RTFUNC_FAIL && !monitor_->error().empty()) {
      out.reason = StopReason::kNonFinite;
      msg << monitor_->error();
    } else if (!rhs_error_.empty()) {
      out.reason = StopReason::kNonFinite;
      msg << rhs_error_ << " (CVODE: " << flag_name(flag) << ")";
    } else {
      out.reason = StopReason::kSolverFailure;
      msg << "CVODE " << flag_name(flag) << " in mode '" << mode_->name << "' at t = " << t;
      if (!last_error_.empty()) msg << ": " << last_error_;
    }
    out.message = msg.str();
    return out;
  }

  /// CVODE continues past a root by itself (it does not report the same root twice).
  void resume_after_root() override {}

  [[nodiscard]] const Vector& state() const override { return state_; }

  void interpolate(double t, VecOut x) override {
    t = std::clamp(t, step_begin_, step_end_);
    check(CVodeGetDky(current_->mem, t, 0, current_->work), "CVodeGetDky");
    x = Eigen::Map<const Vector>(N_VGetArrayPointer(current_->work), n_);
  }
  [[nodiscard]] double step_begin() const override { return step_begin_; }
  [[nodiscard]] double step_end() const override { return step_end_; }

  /// The Nordsieck polynomial of the step: Taylor coefficients y^(k)(t_n)/k! about t_n.
  [[nodiscard]] StepPolynomial step_polynomial(double t_begin, double t_end) override {
    int q = 1;
    CVodeGetLastOrder(current_->mem, &q);  // the order of zn at return (GetDky accepts k <= q)
    StepPolynomial poly;
    poly.t_begin = t_begin;
    poly.t_end = t_end;
    poly.t_ref = step_end_;
    poly.coefficients.resize(n_, q + 1);
    double factorial = 1.0;
    for (int k = 0; k <= q; ++k) {
      if (k > 0) factorial *= k;
      check(CVodeGetDky(current_->mem, step_end_, k, current_->work), "CVodeGetDky");
      poly.coefficients.col(k) = Eigen::Map<const Vector>(N_VGetArrayPointer(current_->work), n_) / factorial;
    }
    return poly;
  }

 private:
  static int rhs_callback(realtype t, N_Vector y, N_Vector ydot, void* data) {
    return static_cast<CvodeBackend*>(data)->eval_rhs(t, y, ydot);
  }
  static int root_callback(realtype t, N_Vector y, realtype* gout, void* data) {
    return static_cast<CvodeBackend*>(data)->eval_roots(t, y, gout);
  }
  static int jac_callback(realtype t, N_Vector y, N_Vector /*fy*/, SUNMatrix jac, void* data, N_Vector /*t1*/,
                          N_Vector /*t2*/, N_Vector /*t3*/) {
    return static_cast<CvodeBackend*>(data)->eval_jacobian(t, y, jac);
  }
  static void error_callback(int /*code*/, const char* module, const char* function, char* msg, void* data) {
    auto* self = static_cast<CvodeBackend*>(data);
    self->last_error_ = std::string(module) + "::" + function + ": " + msg;
  }

  int eval_rhs(realtype t, N_Vector y, N_Vector ydot) {
    ++counters_.rhs_evaluations;
    Eigen::Map<const Vector> x(N_VGetArrayPointer(y), n_);
    Eigen::Map<Vector> dx(N_VGetArrayPointer(ydot), n_);
    try {
      mode_->flow.rhs(t, x, dx);
    } catch (...) {
      pending_ = std::current_exception();
      return -1;
    }
    if (!dx.allFinite()) {
      std::ostringstream msg;
      msg << "flow of mode '" << mode_->name << "' returned a non-finite derivative at t = " << t;
      rhs_error_ = msg.str();
      return 1;  // recoverable: CVODE retries with a smaller step
    }
    return 0;
  }

  int eval_roots(realtype t, N_Vector y, realtype* gout) {
    Eigen::Map<const Vector> x(N_VGetArrayPointer(y), n_);
    try {
      return monitor_->evaluate(t, x, gout) ? 0 : -1;
    } catch (...) {
      pending_ = std::current_exception();
      return -1;
    }
  }

  int eval_jacobian(realtype t, N_Vector y, SUNMatrix jac) {
    ++counters_.jacobian_evaluations;
    Eigen::Map<const Vector> x(N_VGetArrayPointer(y), n_);
    const Flow& flow = mode_->flow;
    try {
      if (SUNMatGetID(jac) == SUNMATRIX_DENSE) {
        Eigen::Map<Matrix> J(SUNDenseMatrix_Data(jac), n_, n_);
        J.setZero();
        flow.jacobian(t, x, J);
        return J.allFinite() ? 0 : 1;
      }
      if (SUNMatGetID(jac) == SUNMATRIX_BAND && flow.sparse_jacobian && flow.has_sparsity()) {
        // O(nnz): fill the band from the sparse Jacobian.
        SparseMatrix& sp = current_->sparse_scratch;
        flow.sparse_jacobian(t, x, sp);
        for (int k = 0; k < sp.outerSize(); ++k) {
          for (SparseMatrix::InnerIterator it(sp, k); it; ++it) {
            SM_ELEMENT_B(jac, it.row(), it.col()) = it.value();
          }
        }
        return 0;
      }
      if (SUNMatGetID(jac) == SUNMATRIX_BAND) {
        Matrix& dense = current_->dense_scratch;
        dense.setZero(n_, n_);
        flow.jacobian(t, x, dense);
        const auto mu = SUNBandMatrix_UpperBandwidth(jac);
        const auto ml = SUNBandMatrix_LowerBandwidth(jac);
        for (sunindextype j = 0; j < n_; ++j) {
          realtype* col = SUNBandMatrix_Column(jac, j);
          for (sunindextype i = std::max<sunindextype>(0, j - mu);
               i <= std::min<sunindextype>(n_ - 1, j + ml); ++i) {
            SM_COLUMN_ELEMENT_B(col, i, j) = dense(i, j);
          }
        }
        return dense.allFinite() ? 0 : 1;
      }
      // Sparse (KLU): the pattern is rewritten every time because CVODE zeroes the matrix.
      SparseMatrix& sp = current_->sparse_scratch;
      if (flow.sparse_jacobian) {
        flow.sparse_jacobian(t, x, sp);
      } else {
        Matrix& dense = current_->dense_scratch;
        dense.setZero(n_, n_);
        flow.jacobian(t, x, dense);
        for (int k = 0; k < sp.outerSize(); ++k) {
          for (SparseMatrix::InnerIterator it(sp, k); it; ++it) it.valueRef() = dense(it.row(), it.col());
        }
      }
      // With the diagonal always in the pattern: SUNDIALS 6.4.1's SUNMatScaleAddI_Sparse
      // otherwise rebuilds the matrix to insert it on every setup, an O(n) pass per column.
      SparseMatrix& full = current_->sparse_with_diagonal;
      full = sp + current_->zero_diagonal;
      full.makeCompressed();
      if (full.nonZeros() > SUNSparseMatrix_NNZ(jac)) {
        throw std::invalid_argument("sparse Jacobian of mode '" + mode_->name +
                                    "' has entries outside Flow::sparsity");
      }
      sunindextype* ptrs = SUNSparseMatrix_IndexPointers(jac);
      sunindextype* rows = SUNSparseMatrix_IndexValues(jac);
      realtype* values = SUNSparseMatrix_Data(jac);
      for (int k = 0; k <= n_; ++k) ptrs[k] = full.outerIndexPtr()[k];
      for (Eigen::Index k = 0; k < full.nonZeros(); ++k) {
        rows[k] = full.innerIndexPtr()[k];
        values[k] = full.valuePtr()[k];
      }
      return 0;
    } catch (...) {
      pending_ = std::current_exception();
      return -1;
    }
  }

  std::unique_ptr<CvodeMode> create(const Mode& mode, double t0, const Vector& x0) {
    auto m = std::make_unique<CvodeMode>();
    const int n = mode.dimension;
    SUNContext ctx = context_.get();
    m->y = N_VNew_Serial(n, ctx);
    m->work = N_VNew_Serial(n, ctx);
    copy_in(x0, m->y);
    const bool bdf = options_.cvode_method == CvodeMethod::kBdf;
    m->mem = CVodeCreate(bdf ? CV_BDF : CV_ADAMS, ctx);
    if (m->mem == nullptr) throw std::runtime_error("CVodeCreate failed");
    check(CVodeSetErrHandlerFn(m->mem, &CvodeBackend::error_callback, this), "CVodeSetErrHandlerFn");
    check(CVodeInit(m->mem, &CvodeBackend::rhs_callback, t0, m->y), "CVodeInit");
    check(CVodeSetUserData(m->mem, this), "CVodeSetUserData");
    if (options_.atol_vector.size() > 0) {
      if (options_.atol_vector.size() != n) {
        std::ostringstream msg;
        msg << "SimulatorOptions::atol_vector: expected " << n << " entries for mode '" << mode.name
            << "', got " << options_.atol_vector.size();
        throw std::invalid_argument(msg.str());
      }
      m->atol = N_VNew_Serial(n, ctx);
      copy_in(options_.atol_vector, m->atol);
      check(CVodeSVtolerances(m->mem, options_.rtol, m->atol), "CVodeSVtolerances");
    } else {
      check(CVodeSStolerances(m->mem, options_.rtol, options_.atol), "CVodeSStolerances");
    }
    check(CVodeSetMaxNumSteps(m->mem, options_.max_steps_per_segment), "CVodeSetMaxNumSteps");
    if (options_.max_step > 0.0) check(CVodeSetMaxStep(m->mem, options_.max_step), "CVodeSetMaxStep");
    if (options_.initial_step > 0.0) {
      check(CVodeSetInitStep(m->mem, options_.initial_step), "CVodeSetInitStep");
    }
    if (bdf) {
      attach_linear_solver(mode, *m);
    } else {
      m->nonlinear_solver = SUNNonlinSol_FixedPoint(m->y, 0, ctx);
      check(CVodeSetNonlinearSolver(m->mem, m->nonlinear_solver), "CVodeSetNonlinearSolver");
    }
    const int ng = static_cast<int>(mode.guards.size());
    if (ng > 0) {
      check(CVodeRootInit(m->mem, ng, &CvodeBackend::root_callback), "CVodeRootInit");
      check(CVodeSetNoInactiveRootWarn(m->mem), "CVodeSetNoInactiveRootWarn");
      m->directions.resize(static_cast<size_t>(ng));
      m->roots_found.assign(static_cast<size_t>(ng), 0);
      for (int i = 0; i < ng; ++i) m->directions[static_cast<size_t>(i)] = monitor_->cvode_direction(i);
    }
    return m;
  }

  void attach_linear_solver(const Mode& mode, CvodeMode& m) {
    const int n = mode.dimension;
    SUNContext ctx = context_.get();
    const Flow& flow = mode.flow;
    switch (options_.linear_solver) {
      case LinearSolver::kDense:
        m.matrix = SUNDenseMatrix(n, n, ctx);
        m.linear_solver = SUNLinSol_Dense(m.y, m.matrix, ctx);
        break;
      case LinearSolver::kBanded:
        if (flow.has_sparsity()) m.sparse_scratch = flow.sparsity;
        m.matrix = SUNBandMatrix(n, options_.band_upper, options_.band_lower, ctx);
        m.linear_solver = SUNLinSol_Band(m.y, m.matrix, ctx);
        break;
      case LinearSolver::kKlu: {
        if (!flow.has_sparsity() || (!flow.sparse_jacobian && !flow.jacobian)) {
          throw std::invalid_argument(
              "the KLU linear solver needs Flow::sparsity and a Jacobian "
              "(sparse_jacobian or jacobian) in mode '" +
              mode.name + "'");
        }
        if (flow.sparsity.rows() != n || flow.sparsity.cols() != n) {
          std::ostringstream msg;
          msg << "Flow::sparsity of mode '" << mode.name << "': expected " << n << "x" << n << ", got "
              << flow.sparsity.rows() << "x" << flow.sparsity.cols();
          throw std::invalid_argument(msg.str());
        }
        m.sparse_scratch = flow.sparsity;
        m.sparse_scratch.makeCompressed();
        {
          std::vector<Eigen::Triplet<double>> diag;
          for (int i = 0; i < n; ++i) diag.emplace_back(i, i, 0.0);
          m.zero_diagonal.resize(n, n);
          m.zero_diagonal.setFromTriplets(diag.begin(), diag.end());
        }
        m.matrix = SUNSparseMatrix(n, n, m.sparse_scratch.nonZeros() + n, CSC_MAT, ctx);
        m.linear_solver = SUNLinSol_KLU(m.y, m.matrix, ctx);
        break;
      }
    }
    if (m.matrix == nullptr || m.linear_solver == nullptr) {
      throw std::runtime_error("could not create the CVODE linear solver for mode '" + mode.name + "'");
    }
    check(CVodeSetLinearSolver(m.mem, m.linear_solver, m.matrix), "CVodeSetLinearSolver");
    const bool user_jacobian = options_.linear_solver == LinearSolver::kKlu || flow.jacobian ||
                               (options_.linear_solver == LinearSolver::kBanded && flow.sparse_jacobian);
    if (user_jacobian) check(CVodeSetJacFn(m.mem, &CvodeBackend::jac_callback), "CVodeSetJacFn");
  }

  void check(int flag, const char* what) const {
    if (flag < 0) {
      std::ostringstream msg;
      msg << what << " failed: " << flag_name(flag);
      if (!last_error_.empty()) msg << " (" << last_error_ << ")";
      throw std::runtime_error(msg.str());
    }
  }
  void copy_in(const Vector& v, N_Vector nv) const {
    Eigen::Map<Vector>(N_VGetArrayPointer(nv), v.size()) = v;
  }
  void copy_out(N_Vector nv, Vector& v) const { v = Eigen::Map<const Vector>(N_VGetArrayPointer(nv), n_); }

  const HybridSystem& system_;
  const SimulatorOptions& options_;
  SolverCounters& counters_;
  SunContext context_;
  std::vector<std::unique_ptr<CvodeMode>> modes_;
  CvodeMode* current_ = nullptr;
  const Mode* mode_ = nullptr;
  GuardMonitor* monitor_ = nullptr;
  int n_ = 0;
  Vector state_;
  double t_ = 0.0;
  double t_stop_ = 0.0;
  double step_begin_ = 0.0;
  double step_end_ = 0.0;
  std::string rhs_error_;
  std::string last_error_;
};

}  // namespace

std::unique_ptr<IntegratorBackend> make_cvode_backend(const HybridSystem& system,
                                                      const SimulatorOptions& options,
                                                      SolverCounters& counters) {
  return std::make_unique<CvodeBackend>(system, options, counters);
}

}  // namespace stride::hybrid::detail
