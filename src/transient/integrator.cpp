#include "isusim/transient/integrator.h"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <fmt/format.h>
#include <limits>
#include <string>

#include "isusim/core/error.h"

namespace isusim {

struct Integrator::Impl {
  OdeSystem* system = nullptr;
  std::size_t n = 0;
  std::size_t coupled = 0;
  std::size_t root_count = 0;
  IntegratorOptions options;
  SUNContext context = nullptr;
  N_Vector y = nullptr;         ///< the solution at `t`
  N_Vector abstol = nullptr;
  N_Vector ewt = nullptr;       ///< scratch: error weights for the Jacobian
  N_Vector ftemp = nullptr;     ///< scratch: f at a perturbed y
  N_Vector slope = nullptr;     ///< scratch: the interpolant's derivative for the event functions
  SUNMatrix matrix = nullptr;
  SUNLinearSolver solver = nullptr;
  void* cvode = nullptr;
  double t = 0;
  std::vector<int> roots;
  // Statistics of the CVODE runs before the last (re)initialisation.
  long steps_before = 0;
  long rhs_before = 0;
  long restarts = 0;
  std::exception_ptr error;     ///< what the system threw inside a callback
  std::string message;          ///< CVODE's last error message

  ~Impl() {
    if (cvode != nullptr) CVodeFree(&cvode);
    if (solver != nullptr) SUNLinSolFree(solver);
    if (matrix != nullptr) SUNMatDestroy(matrix);
    for (N_Vector v : {y, abstol, ewt, ftemp, slope}) {
      if (v != nullptr) N_VDestroy(v);
    }
    if (context != nullptr) SUNContext_Free(&context);
  }

  std::span<double> view(N_Vector v) const { return {N_VGetArrayPointer(v), n}; }

  void check(int flag, const char* what) const {
    if (flag < 0) {
      throw NumericalError(fmt::format("time integration (CVODE): {} failed: {} {}", what,
                                       CVodeGetReturnFlagName(flag), message));
    }
  }

  long cvode_steps() const {
    long k = 0;
    CVodeGetNumSteps(cvode, &k);
    return k;
  }
  long cvode_rhs() const {
    long a = 0;
    long b = 0;
    CVodeGetNumRhsEvals(cvode, &a);
    CVodeGetNumLinRhsEvals(cvode, &b);
    return a + b;
  }

  void reinit(double t0, std::span<const double> y0) {
    steps_before += cvode_steps();
    rhs_before += cvode_rhs();
    ++restarts;
    std::copy(y0.begin(), y0.end(), view(y).begin());
    t = t0;
    error = nullptr;
    check(CVodeReInit(cvode, t0, y), "CVodeReInit");
  }
};

namespace {

Integrator::Impl& impl_of(void* user_data) { return *static_cast<Integrator::Impl*>(user_data); }

// A callback's exception is kept for the caller; an InputError (a trial state
// outside the model's validity) is recoverable: CVODE tries a smaller step.
int stash(Integrator::Impl& impl) {
  impl.error = std::current_exception();
  try {
    throw;
  } catch (const InputError&) {
    return 1;
  } catch (...) {
    return -1;
  }
}

int rhs_callback(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) {
  Integrator::Impl& impl = impl_of(user_data);
  try {
    const std::span<double> out = impl.view(ydot);
    impl.system->rhs(t, impl.view(y), out);
    for (const double v : out) {
      if (!std::isfinite(v)) return 1;  // recoverable: a smaller step may avoid it
    }
    return 0;
  } catch (...) {
    return stash(impl);
  }
}

// The interpolating polynomial's derivative at t, computed on the first request.
class InterpolantRate final : public OdeSystem::SolutionRate {
 public:
  InterpolantRate(Integrator::Impl& impl, double t) : impl_(impl), t_(t) {}
  std::span<const double> get() override;

 private:
  Integrator::Impl& impl_;
  double t_;
  bool done_ = false;
};

std::span<const double> InterpolantRate::get() {
  if (!done_) {
    if (CVodeGetDky(impl_.cvode, t_, 1, impl_.slope) < 0) {
      throw NumericalError(fmt::format("time integration: no dense output at t = {:.17g} s for the event functions", t_));
    }
    done_ = true;
  }
  return impl_.view(impl_.slope);
}

int root_callback(sunrealtype t, N_Vector y, sunrealtype* g, void* user_data) {
  Integrator::Impl& impl = impl_of(user_data);
  try {
    InterpolantRate rate(impl, t);
    impl.system->roots(t, impl.view(y), rate, std::span<double>(g, impl.root_count));
    return 0;
  } catch (...) {
    impl.error = std::current_exception();
    return -1;
  }
}

// The difference-quotient Jacobian of CVODE's dense solver (cvLsDenseDQJac),
// on the coupled columns only: the quadrature columns are zero.
int jacobian_callback(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void* user_data, N_Vector, N_Vector,
                      N_Vector) {
  Integrator::Impl& impl = impl_of(user_data);
  try {
    sunrealtype h = 0;
    CVodeGetCurrentStep(impl.cvode, &h);
    CVodeGetErrWeights(impl.cvode, impl.ewt);
    const double uround = std::numeric_limits<double>::epsilon();
    const double srur = std::sqrt(uround);
    const double fnorm = N_VWrmsNorm(fy, impl.ewt);
    const double min_inc =
        fnorm != 0.0 ? 1000.0 * std::fabs(h) * uround * static_cast<double>(impl.n) * fnorm : 1.0;
    const std::span<double> yv = impl.view(y);
    const std::span<const double> f0 = impl.view(fy);
    const std::span<double> f1 = impl.view(impl.ftemp);
    const std::span<const double> w = impl.view(impl.ewt);
    SUNMatZero(J);
    for (std::size_t j = 0; j < impl.coupled; ++j) {
      const double saved = yv[j];
      const double inc = std::max(srur * std::fabs(saved), min_inc / w[j]);
      yv[j] = saved + inc;
      impl.system->rhs(t, yv, f1);
      yv[j] = saved;
      sunrealtype* col = SUNDenseMatrix_Column(J, static_cast<sunindextype>(j));
      const double inv = 1.0 / inc;
      for (std::size_t i = 0; i < impl.n; ++i) col[i] = (f1[i] - f0[i]) * inv;
    }
    for (const double v : std::span<const double>(SUNDenseMatrix_Data(J), impl.n * impl.n)) {
      if (!std::isfinite(v)) return 1;
    }
    return 0;
  } catch (...) {
    return stash(impl);
  }
}

// The serial vector operations CVODE calls most, as plain loops. Each gives
// the bits of SUNDIALS' serial kernel: that kernel picks a formula by the
// coefficients (y + a x, x - y, a x + y, ...), and all of them round like
// a x + b y except a (x + y) for a = b and a (x - y) for a = -b (|a| != 1),
// which are kept; the fused combinations accumulate in the same order.
namespace kernels {

// f(i) for i < n, straight-line code for the small sizes the time-domain unit
// has (the vectoriser's alias checks and remainder loops cost more than two
// components take).
template <class F>
inline void each(sunindextype n, F&& f) {
  switch (n) {
    case 2: f(0); f(1); return;
    case 3: f(0); f(1); f(2); return;
    default:
      for (sunindextype i = 0; i < n; ++i) f(i);
  }
}

void linear_sum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z) {
  const sunindextype n = NV_LENGTH_S(x);
  const sunrealtype* xd = NV_DATA_S(x);
  const sunrealtype* yd = NV_DATA_S(y);
  sunrealtype* zd = NV_DATA_S(z);
  const bool unit = a == 1.0 || a == -1.0;
  if (a == b && !unit) {
    each(n, [&](sunindextype i) { zd[i] = a * (xd[i] + yd[i]); });
  } else if (a == -b && !unit) {
    each(n, [&](sunindextype i) { zd[i] = a * (xd[i] - yd[i]); });
  } else {
    each(n, [&](sunindextype i) { zd[i] = a * xd[i] + b * yd[i]; });
  }
}

void scale(sunrealtype c, N_Vector x, N_Vector z) {
  const sunindextype n = NV_LENGTH_S(x);
  const sunrealtype* xd = NV_DATA_S(x);
  sunrealtype* zd = NV_DATA_S(z);
  each(n, [&](sunindextype i) { zd[i] = c * xd[i]; });
}

void constant(sunrealtype c, N_Vector z) {
  const sunindextype n = NV_LENGTH_S(z);
  sunrealtype* zd = NV_DATA_S(z);
  each(n, [&](sunindextype i) { zd[i] = c; });
}

sunrealtype wrms_norm(N_Vector x, N_Vector w) {
  const sunindextype n = NV_LENGTH_S(x);
  const sunrealtype* xd = NV_DATA_S(x);
  const sunrealtype* wd = NV_DATA_S(w);
  sunrealtype sum = 0.0;
  each(n, [&](sunindextype i) {
    const sunrealtype p = xd[i] * wd[i];
    sum += p * p;
  });
  return std::sqrt(sum / static_cast<sunrealtype>(n));
}

int linear_combination(int nvec, sunrealtype* c, N_Vector* X, N_Vector z) {
  if (nvec < 1) return -1;
  if (nvec == 1) {
    scale(c[0], X[0], z);
    return 0;
  }
  if (nvec == 2) {
    linear_sum(c[0], X[0], c[1], X[1], z);
    return 0;
  }
  const sunindextype n = NV_LENGTH_S(z);
  sunrealtype* zd = NV_DATA_S(z);
  each(n, [&](sunindextype j) {
    sunrealtype acc = c[0] * NV_DATA_S(X[0])[j];
    for (int i = 1; i < nvec; ++i) acc += c[i] * NV_DATA_S(X[i])[j];
    zd[j] = acc;
  });
  return 0;
}

int scale_add_multi(int nvec, sunrealtype* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  if (nvec < 1) return -1;
  if (nvec == 1) {
    linear_sum(a[0], x, 1.0, Y[0], Z[0]);
    return 0;
  }
  const sunindextype n = NV_LENGTH_S(x);
  const sunrealtype* xd = NV_DATA_S(x);
  for (int i = 0; i < nvec; ++i) {
    const sunrealtype* yd = NV_DATA_S(Y[i]);
    sunrealtype* zd = NV_DATA_S(Z[i]);
    each(n, [&](sunindextype j) { zd[j] = a[i] * xd[j] + yd[j]; });
  }
  return 0;
}

// On v's operations table, which the vectors cloned from it (CVODE's) copy.
void install(N_Vector v) {
  v->ops->nvlinearsum = linear_sum;
  v->ops->nvscale = scale;
  v->ops->nvconst = constant;
  v->ops->nvwrmsnorm = wrms_norm;
  v->ops->nvlinearcombination = linear_combination;
  v->ops->nvscaleaddmulti = scale_add_multi;
}

}  // namespace kernels

void error_handler(int /*code*/, const char* module, const char* function, char* msg, void* user_data) {
  impl_of(user_data).message = fmt::format("({} {}: {})", module, function, msg);
}

}  // namespace

Integrator::Integrator(OdeSystem& system, const IntegratorOptions& options, double t0, std::span<const double> y0)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.system = &system;
  m.n = y0.size();
  m.options = options;
  m.coupled = options.coupled_states == 0 ? m.n : std::min(options.coupled_states, m.n);
  m.root_count = options.root_count;
  m.roots.assign(m.root_count, 0);
  m.t = t0;
  if (m.n == 0) throw InputError("time integration: the system has no states");
  if (options.absolute_tolerances.size() != m.n) {
    throw InputError(fmt::format("time integration: {} absolute tolerances for {} states",
                                 options.absolute_tolerances.size(), m.n));
  }
  for (const double a : options.absolute_tolerances) {
    if (!(a > 0.0 && std::isfinite(a))) throw InputError(fmt::format("time integration: absolute tolerance {}", a));
  }
  if (!(options.relative_tolerance > 0.0 && options.relative_tolerance < 1.0)) {
    throw InputError(fmt::format("time integration: relative tolerance {}", options.relative_tolerance));
  }
  for (const double v : y0) {
    if (!std::isfinite(v)) throw NumericalError("time integration: a non-finite initial state");
  }
  if (SUNContext_Create(nullptr, &m.context) != 0) throw NumericalError("time integration: SUNContext_Create failed");
  const auto n = static_cast<sunindextype>(m.n);
  m.y = N_VNew_Serial(n, m.context);
  m.abstol = N_VNew_Serial(n, m.context);
  m.ewt = N_VNew_Serial(n, m.context);
  m.ftemp = N_VNew_Serial(n, m.context);
  m.slope = N_VNew_Serial(n, m.context);
  if (m.y == nullptr || m.abstol == nullptr || m.ewt == nullptr || m.ftemp == nullptr || m.slope == nullptr) {
    throw NumericalError("time integration: cannot allocate the vectors");
  }
  N_VEnableFusedOps_Serial(m.y, 1);  // fewer calls per step for a small system
  if (options.small_vector_kernels) kernels::install(m.y);
  std::copy(y0.begin(), y0.end(), m.view(m.y).begin());
  std::copy(options.absolute_tolerances.begin(), options.absolute_tolerances.end(), m.view(m.abstol).begin());
  m.cvode = CVodeCreate(CV_BDF, m.context);
  if (m.cvode == nullptr) throw NumericalError("time integration: CVodeCreate failed");
  m.check(CVodeSetErrHandlerFn(m.cvode, error_handler, &m), "CVodeSetErrHandlerFn");
  m.check(CVodeInit(m.cvode, rhs_callback, t0, m.y), "CVodeInit");
  m.check(CVodeSetUserData(m.cvode, &m), "CVodeSetUserData");
  m.check(CVodeSVtolerances(m.cvode, options.relative_tolerance, m.abstol), "CVodeSVtolerances");
  m.matrix = SUNDenseMatrix(n, n, m.context);
  m.solver = SUNLinSol_Dense(m.y, m.matrix, m.context);
  if (m.matrix == nullptr || m.solver == nullptr) throw NumericalError("time integration: dense solver setup failed");
  m.check(CVodeSetLinearSolver(m.cvode, m.solver, m.matrix), "CVodeSetLinearSolver");
  if (m.coupled < m.n) m.check(CVodeSetJacFn(m.cvode, jacobian_callback), "CVodeSetJacFn");
  if (options.max_step_s > 0.0) m.check(CVodeSetMaxStep(m.cvode, options.max_step_s), "CVodeSetMaxStep");
  m.check(CVodeSetMaxHnilWarns(m.cvode, -1), "CVodeSetMaxHnilWarns");
  if (m.root_count > 0) {
    m.check(CVodeRootInit(m.cvode, static_cast<int>(m.root_count), root_callback), "CVodeRootInit");
    std::vector<int> rising(m.root_count, 1);
    m.check(CVodeSetRootDirection(m.cvode, rising.data()), "CVodeSetRootDirection");
    m.check(CVodeSetNoInactiveRootWarn(m.cvode), "CVodeSetNoInactiveRootWarn");
  }
}

Integrator::~Integrator() = default;
Integrator::Integrator(Integrator&&) noexcept = default;
Integrator& Integrator::operator=(Integrator&&) noexcept = default;

StepEnd Integrator::step(double t_stop) {
  Impl& m = *impl_;
  if (!(t_stop > m.t)) {
    throw NumericalError(fmt::format("time integration: stop time {:.17g} s is not after the current time {:.17g} s",
                                     t_stop, m.t));
  }
  m.check(CVodeSetStopTime(m.cvode, t_stop), "CVodeSetStopTime");
  m.error = nullptr;
  sunrealtype t_ret = m.t;
  const int flag = CVode(m.cvode, t_stop, m.y, &t_ret, CV_ONE_STEP);
  if (flag < 0) {
    if (m.error) std::rethrow_exception(m.error);
    throw NumericalError(fmt::format("time integration (CVODE) failed at t = {:.9g} s: {} {}", m.t,
                                     CVodeGetReturnFlagName(flag), m.message));
  }
  m.error = nullptr;  // a recoverable failure that CVODE got past
  m.t = t_ret;
  if (flag == CV_ROOT_RETURN) {
    m.check(CVodeGetRootInfo(m.cvode, m.roots.data()), "CVodeGetRootInfo");
    for (int& r : m.roots) r = r > 0 ? 1 : 0;
    return StepEnd::root;
  }
  std::fill(m.roots.begin(), m.roots.end(), 0);
  return flag == CV_TSTOP_RETURN ? StepEnd::stop : StepEnd::step;
}

double Integrator::time() const { return impl_->t; }

std::span<const double> Integrator::state() const { return impl_->view(impl_->y); }

void Integrator::interpolate(double t, std::span<double> y) const {
  Impl& m = *impl_;
  m.check(CVodeGetDky(m.cvode, t, 0, m.ftemp), "CVodeGetDky (dense output)");
  const std::span<const double> out = m.view(m.ftemp);
  std::copy(out.begin(), out.end(), y.begin());
}

void Integrator::interpolate_rate(double t, std::span<double> ydot) const {
  Impl& m = *impl_;
  m.check(CVodeGetDky(m.cvode, t, 1, m.ftemp), "CVodeGetDky (dense output, rate)");
  const std::span<const double> out = m.view(m.ftemp);
  std::copy(out.begin(), out.end(), ydot.begin());
}

std::span<const int> Integrator::roots_found() const { return impl_->roots; }

void Integrator::restart(std::span<const double> y) { impl_->reinit(impl_->t, y); }

IntegratorSnapshot Integrator::snapshot() {
  Impl& m = *impl_;
  std::vector<double> y(m.view(m.y).begin(), m.view(m.y).end());
  m.reinit(m.t, y);  // the live run continues from the same fresh start as a restored one
  return IntegratorSnapshot{m.t, std::move(y), steps(), rhs_evaluations(), m.restarts};
}

void Integrator::restore(const IntegratorSnapshot& s) {
  Impl& m = *impl_;
  if (s.y.size() != m.n) {
    throw InputError(fmt::format("time integration: a snapshot of {} states restored into {}", s.y.size(), m.n));
  }
  m.reinit(s.t_s, s.y);
  m.steps_before = s.steps;
  m.rhs_before = s.rhs_evaluations;
  m.restarts = s.restarts;
}

long Integrator::steps() const { return impl_->steps_before + impl_->cvode_steps(); }
long Integrator::rhs_evaluations() const { return impl_->rhs_before + impl_->cvode_rhs(); }
long Integrator::restarts() const { return impl_->restarts; }
std::size_t Integrator::size() const { return impl_->n; }

}  // namespace isusim
