// `erts_per_state`: per-state ERTS (the paper, Sec. 3.3 and 6). Eq. 1 with the state's own
// uncertainty in place of a global error signal:
//     tau(s) = tau_min + (tau_max - tau_min) u(s) / (u(s) + kappa),
// u(s) >= 0 the `uncertainty` role's estimate (state_uncertainty_net) of the `world_model`
// role's H-step chained prediction error (dynamics) from state s. kappa is in the error's units:
// the RMS over state dims of the policy's observation (normalised when ppo's `normalize` role is
// on, where 1 is about one standard deviation of a state dim).
//
// Needs "uncertainty" (a component of the role uncertainty, which itself needs a world_model)
// and "per_state" (an agent that asks tau per sample and shows its rollouts: ppo provides it;
// dqn and grpo do not, so they reject it before training).
//
// Its factory builds the world model and the uncertainty net from the trial config's
// `world_model` and `uncertainty` roles. init() draws both networks from the model stream
// (world model first). After each rollout, observe_rollout(): trains the world model on its
// ring, computes the rollout's chained errors with the trained model, trains the uncertainty
// net on (s_t, e_t), then evaluates u and tau on the rollout's states for the curves.
// tau_at(s) is u's forward pass on s then Eq. 1: before the first rollout it answers with the
// freshly initialised net's u(s) (about 0.7 near s = 0, so tau near the middle of its range for
// kappa = 1). tau() is the mean tau(s) over the last rollout's states under the net trained on
// it (tau_of_u(0) = tau_min before any rollout).
//
// Curves (x = env steps, one point per rollout): model_loss (the world model's mean minibatch
// MSE), chained_error (mean e_t), uncertainty_loss, u_mean, u_std, tau_s_mean, tau_s_std (u and
// tau(s) over the rollout's states after training).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "components/registry.hpp"
#include "components/temperature/per_state.hpp"
#include "components/temperature/temperature.hpp"
#include "components/uncertainty/state_uncertainty_net.hpp"
#include "components/world_model/dynamics.hpp"

namespace erts {

class ErtsPerStateTemperature final : public Temperature, public PerStateTemperature {
 public:
  struct Config {
    double tau_min = 0.1;  // Table 1's range (tau_range.hpp)
    double tau_max = 2.0;
    double kappa = 1.0;    // no paper value; 1 = one observation std of chained error (normalised obs)
    bool operator==(const Config&) const = default;
    static Config from(const ParamSet& p);
  };
  static ComponentInfo info();

  ErtsPerStateTemperature(const Config& c, std::unique_ptr<DynamicsModel> world_model,
                          std::unique_ptr<StateUncertaintyNet> uncertainty);

  // Eq. 1 at uncertainty u >= 0 (u = +inf gives tau_max).
  static double tau_of_u(double u, double kappa, double tau_min, double tau_max) {
    if (std::isinf(u)) return tau_max;
    return tau_min + (tau_max - tau_min) * u / (u + kappa);
  }

  double tau() const override { return tau_; }
  double signal() const override { return u_mean_; }
  PerStateTemperature* per_state() override { return this; }
  double tau_at(std::span<const float> obs) override;
  void init(rng::Generator& model_rng) override;
  void observe_rollout(const RolloutTransitions& r, rng::Generator& model_rng) override;
  void log(TrialLog& log, double x) const override;
  std::vector<double> parameters() const override;
  bool checkpointable() const override { return true; }
  std::vector<double> state() const override;
  void set_state(std::span<const double> s) override;

  DynamicsModel& world_model() { return *wm_; }
  StateUncertaintyNet& uncertainty() { return *un_; }
  const std::vector<float>& last_chained_errors() const { return errs_; }
  // Wall-clock seconds of the last observe_rollout() in the world model (training and chained
  // errors) and in the uncertainty net (training and evaluation): for the cost split, never
  // part of a digest.
  double wall_world_model() const { return wall_wm_; }
  double wall_uncertainty() const { return wall_un_; }

 private:
  Config c_;
  std::unique_ptr<DynamicsModel> wm_;
  std::unique_ptr<StateUncertaintyNet> un_;
  double tau_;
  bool observed_ = false;
  double model_loss_ = 0, chained_ = 0, un_loss_ = 0, u_mean_ = 0, u_std_ = 0, tau_mean_ = 0,
         tau_std_ = 0;
  double wall_wm_ = 0, wall_un_ = 0;
  std::vector<float> errs_, us_;
};

// The temperature's factory: builds the world model and uncertainty net from the trial's roles.
std::unique_ptr<Temperature> make_erts_per_state(const ParamSet& p, const BuildContext& ctx);

}  // namespace erts
