/// \file kinsol_orbit.cpp
/// The periodic-orbit Newton solve through SUNDIALS KINSOL (KIN_LINESEARCH), with the dense
/// Jacobian DP − I from the finite-difference or variational monodromy.

#include <kinsol/kinsol.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cstdlib>
#include <stdexcept>

#include "stride/analysis/periodic_orbit.hpp"

namespace stride::analysis::detail {
namespace {

using hybrid::Matrix;
using hybrid::Vector;

struct KinsolData {
  PoincareMap* map;
  const OrbitOptions* options;
  PeriodicOrbit* orbit;
  std::string last_failure;
  std::string kinsol_message;
};

int residual(N_Vector u, N_Vector f, void* user) {
  auto* d = static_cast<KinsolData*>(user);
  const auto n = static_cast<Eigen::Index>(N_VGetLength(u));
  const Vector z = Eigen::Map<const Vector>(N_VGetArrayPointer(u), n);
  try {
    const PoincareReturn r = d->map->evaluate(d->map->from_chart(z));
    ++d->orbit->map_evaluations;
    if (!r.ok()) {
      d->last_failure = std::string(to_string(r.failure)) + " — " + r.message;
      return 1;  // recoverable: KINSOL's line search backs off
    }
    const Vector res = d->map->to_chart(r.state) - z;
    Eigen::Map<Vector>(N_VGetArrayPointer(f), n) = res;
    d->orbit->residual_history.push_back(res.lpNorm<Eigen::Infinity>() /
                                         std::max(1.0, z.lpNorm<Eigen::Infinity>()));
    return 0;
  } catch (const std::exception& e) {
    d->last_failure = e.what();
    return 1;
  }
}

int jacobian(N_Vector u, N_Vector /*fu*/, SUNMatrix jac, void* user, N_Vector /*t1*/, N_Vector /*t2*/) {
  auto* d = static_cast<KinsolData*>(user);
  const auto n = static_cast<Eigen::Index>(N_VGetLength(u));
  const Vector z = Eigen::Map<const Vector>(N_VGetArrayPointer(u), n);
  const Vector x = d->map->from_chart(z);
  const MapJacobian j = d->options->jacobian == JacobianMethod::kVariational
                            ? jacobian_variational(*d->map, x)
                            : jacobian_finite_differences(*d->map, x);
  d->orbit->map_evaluations += j.map_evaluations;
  if (!j.ok()) {
    d->last_failure = j.message;
    return 1;
  }
  Eigen::Map<Matrix>(SUNDenseMatrix_Data(jac), n, n) = j.chart - Matrix::Identity(n, n);
  return 0;
}

void quiet_errors(int /*code*/, const char* module, const char* function, char* msg, void* user) {
  static_cast<KinsolData*>(user)->kinsol_message = std::string(module) + "::" + function + ": " + msg;
}

}  // namespace

bool kinsol_fixed_point(PoincareMap& map, Vector& z, const OrbitOptions& options, PeriodicOrbit& orbit) {
  SUNContext ctx = nullptr;
  if (SUNContext_Create(nullptr, &ctx) != 0) throw std::runtime_error("SUNContext_Create failed");
  const auto n = static_cast<sunindextype>(z.size());
  N_Vector u = N_VNew_Serial(n, ctx);
  N_Vector scale = N_VNew_Serial(n, ctx);
  SUNMatrix jmat = SUNDenseMatrix(n, n, ctx);
  SUNLinearSolver ls = SUNLinSol_Dense(u, jmat, ctx);
  void* kmem = KINCreate(ctx);
  Eigen::Map<Vector>(N_VGetArrayPointer(u), z.size()) = z;
  N_VConst(1.0, scale);
  KinsolData data{&map, &options, &orbit, {}, {}};
  int flag = KINSetErrHandlerFn(kmem, quiet_errors, &data);
  if (flag == KIN_SUCCESS) flag = KINInit(kmem, residual, u);
  if (flag == KIN_SUCCESS) flag = KINSetUserData(kmem, &data);
  if (flag == KIN_SUCCESS) flag = KINSetLinearSolver(kmem, ls, jmat);
  if (flag == KIN_SUCCESS) flag = KINSetJacFn(kmem, jacobian);
  if (flag == KIN_SUCCESS) flag = KINSetMaxSetupCalls(kmem, 1);  // a fresh Jacobian every iteration
  if (flag == KIN_SUCCESS) flag = KINSetNumMaxIters(kmem, options.max_iterations);
  if (flag == KIN_SUCCESS)
    flag = KINSetFuncNormTol(kmem, options.tolerance * std::max(1.0, z.lpNorm<Eigen::Infinity>()));
  if (flag == KIN_SUCCESS) flag = KINSetScaledStepTol(kmem, 1e-15);
  if (flag == KIN_SUCCESS) flag = KINSetPrintLevel(kmem, 0);
  if (flag == KIN_SUCCESS) flag = KINSol(kmem, u, KIN_LINESEARCH, scale, scale);
  long iterations = 0;
  KINGetNumNonlinSolvIters(kmem, &iterations);
  orbit.iterations = static_cast<int>(iterations);
  z = Eigen::Map<const Vector>(N_VGetArrayPointer(u), z.size());
  const bool ok = flag == KIN_SUCCESS || flag == KIN_INITIAL_GUESS_OK;
  if (!ok) {
    char* name = KINGetReturnFlagName(flag);
    orbit.reason = std::string("KINSOL: ") + (name != nullptr ? name : "failure");
    std::free(name);
    if (!data.kinsol_message.empty()) orbit.reason += ": " + data.kinsol_message;
    if (!data.last_failure.empty()) orbit.reason += " (last map failure: " + data.last_failure + ")";
  }
  KINFree(&kmem);
  SUNLinSolFree(ls);
  SUNMatDestroy(jmat);
  N_VDestroy(scale);
  N_VDestroy(u);
  SUNContext_Free(&ctx);
  return ok;
}

}  // namespace stride::analysis::detail
