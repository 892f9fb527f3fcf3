#include "envs/classic/integrator.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <stdexcept>

#include "core/error.hpp"

namespace erts::envs::classic {

Integrator parse_integrator(const std::string& name) {
  if (name == "euler") return Integrator::Euler;
  if (name == "semi-implicit-euler") return Integrator::SemiImplicitEuler;
  if (name == "rk4") return Integrator::RK4;
  if (name == "cvode") return Integrator::Cvode;
  throw BadInput("unknown integrator '" + name + "'");
}

std::vector<ParamSpec> integrator_specs(std::vector<std::string> choices, double default_dt,
                                        const std::string& dt_doc) {
  std::vector<ParamSpec> s;
  ParamSpec integ;
  integ.name = "integrator";
  integ.type = ParamType::Enum;
  integ.def = choices.front();
  choices.push_back("cvode");
  integ.choices = choices;
  integ.doc = "time integration over each control interval; default " + integ.def +
              " as Gymnasium; cvode: SUNDIALS CVODE (Adams, fixed-point) at rtol/atol";
  s.push_back(integ);

  ParamSpec dt;
  dt.name = "dt";
  dt.type = ParamType::Double;
  dt.def = format_double(default_dt);
  dt.lo = 0.0;
  dt.lo_open = true;
  dt.hi = 1.0;
  dt.doc = dt_doc;
  s.push_back(dt);

  ParamSpec rtol;
  rtol.name = "rtol";
  rtol.type = ParamType::Double;
  rtol.def = "1e-8";
  rtol.lo = 1e-14;
  rtol.hi = 1e-2;
  rtol.doc = "CVODE relative tolerance (integrator=cvode only)";
  s.push_back(rtol);

  ParamSpec atol;
  atol.name = "atol";
  atol.type = ParamType::Double;
  atol.def = "1e-10";
  atol.lo = 1e-16;
  atol.hi = 1e-2;
  atol.doc = "CVODE absolute tolerance (integrator=cvode only)";
  s.push_back(atol);
  return s;
}

IntegratorConfig IntegratorConfig::from(const ParamSet& p) {
  IntegratorConfig c;
  c.integrator = parse_integrator(p.get_string("integrator"));
  c.dt = p.get_double("dt");
  c.rtol = p.get_double("rtol");
  c.atol = p.get_double("atol");
  return c;
}

struct CvodeIntegrator::Impl {
  SUNContext ctx = nullptr;
  N_Vector y = nullptr;
  SUNNonlinearSolver nls = nullptr;
  void* mem = nullptr;
  Rhs rhs = nullptr;
  double u = 0.0;
  int n = 0;
  std::string last_error;

  static int f(sunrealtype, N_Vector y, N_Vector ydot, void* user) {
    auto* self = static_cast<Impl*>(user);
    self->rhs(N_VGetArrayPointer(y), self->u, N_VGetArrayPointer(ydot));
    return 0;
  }
  static void on_error(int, const char* module, const char* function, char* msg, void* user) {
    static_cast<Impl*>(user)->last_error =
        std::string(module) + "." + function + ": " + (msg ? msg : "");
  }
  void check(int flag, const char* what) const {
    if (flag < 0)
      throw std::runtime_error(std::string("CVODE ") + what + " failed (" + std::to_string(flag) +
                               ")" + (last_error.empty() ? "" : ": " + last_error));
  }
  ~Impl() {
    if (mem) CVodeFree(&mem);
    if (nls) SUNNonlinSolFree(nls);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  }
};

CvodeIntegrator::CvodeIntegrator(int n, Rhs rhs, double rtol, double atol)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.rhs = rhs;
  m.n = n;
  if (SUNContext_Create(nullptr, &m.ctx) != 0) throw std::runtime_error("SUNContext_Create failed");
  m.y = N_VNew_Serial(n, m.ctx);
  if (!m.y) throw std::runtime_error("N_VNew_Serial failed");
  N_VConst(0.0, m.y);
  m.mem = CVodeCreate(CV_ADAMS, m.ctx);
  if (!m.mem) throw std::runtime_error("CVodeCreate failed");
  m.check(CVodeSetErrHandlerFn(m.mem, &Impl::on_error, &m), "SetErrHandlerFn");
  m.check(CVodeInit(m.mem, &Impl::f, 0.0, m.y), "Init");
  m.check(CVodeSStolerances(m.mem, rtol, atol), "SStolerances");
  m.check(CVodeSetUserData(m.mem, &m), "SetUserData");
  m.nls = SUNNonlinSol_FixedPoint(m.y, 0, m.ctx);
  if (!m.nls) throw std::runtime_error("SUNNonlinSol_FixedPoint failed");
  m.check(CVodeSetNonlinearSolver(m.mem, m.nls), "SetNonlinearSolver");
  m.check(CVodeSetMaxNumSteps(m.mem, 1000000), "SetMaxNumSteps");
}

CvodeIntegrator::~CvodeIntegrator() = default;

void CvodeIntegrator::advance(double* y, double u, double dt) {
  Impl& m = *impl_;
  double* v = N_VGetArrayPointer(m.y);
  for (int i = 0; i < m.n; ++i) v[i] = y[i];
  m.u = u;
  m.last_error.clear();
  m.check(CVodeReInit(m.mem, 0.0, m.y), "ReInit");
  // Stop exactly at the interval end: the control changes there, so no step may cross it.
  m.check(CVodeSetStopTime(m.mem, dt), "SetStopTime");
  sunrealtype t = 0.0;
  m.check(CVode(m.mem, dt, m.y, &t, CV_NORMAL), "CVode");
  for (int i = 0; i < m.n; ++i) y[i] = v[i];
}

}  // namespace erts::envs::classic
