// Shared pieces of the classic-control envs that are ODEs (CartPole, Acrobot, Pendulum): the
// `integrator`, `rtol`, `atol` and `dt` parameters, and a CVODE wrapper that integrates the
// same continuous equations as the env's own fixed-step scheme over one control interval.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "core/params.hpp"

namespace erts::envs::classic {

enum class Integrator {
  Euler,              // CartPole's kinematics_integrator == "euler" (cartpole.py:185-189)
  SemiImplicitEuler,  // CartPole's other branch (cartpole.py:190-194); Pendulum's scheme
  RK4,                // Acrobot's rk4() (acrobot.py:415-461), one step per control interval
  Cvode,              // SUNDIALS CVODE over the control interval, held control
};
Integrator parse_integrator(const std::string& name);

// The parameter specs every ODE env shares. `choices` lists the fixed-step schemes that env
// offers (Gymnasium's own first, the default); "cvode" is appended.
std::vector<ParamSpec> integrator_specs(std::vector<std::string> choices, double default_dt,
                                        const std::string& dt_doc);

// Settings read from a ParamSet built with integrator_specs.
struct IntegratorConfig {
  Integrator integrator = Integrator::Euler;
  double dt = 0.0;    // control interval [s]
  double rtol = 0.0;  // CVODE relative tolerance
  double atol = 0.0;  // CVODE absolute tolerance
  static IntegratorConfig from(const ParamSet& p);
};

// CVODE (SUNDIALS 6.4) with the Adams-Moulton method and fixed-point (functional) iteration:
// the classic-control ODEs are smooth and non-stiff, so the variable-order Adams family (up to
// order 12) reaches tight tolerances in few steps and needs no Jacobian or linear solver.
// Everything (context, vector, solver memory) is allocated once here; advance() reuses it
// (CVodeReInit does not allocate).
class CvodeIntegrator {
 public:
  // dy/dt = rhs(y, u), with a control u held constant over the interval.
  using Rhs = void (*)(const double* y, double u, double* ydot);
  CvodeIntegrator(int n, Rhs rhs, double rtol, double atol);
  ~CvodeIntegrator();
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  // y(0) -> y(dt) in place, control u held. Throws std::runtime_error when CVODE fails.
  void advance(double* y, double u, double dt);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace erts::envs::classic
