#include "components/temperature/erts_per_state.hpp"

#include <chrono>
#include <cmath>

#include "components/roles.hpp"
#include "components/temperature/tau_range.hpp"
#include "core/error.hpp"

namespace erts {

namespace {
using Config = ErtsPerStateTemperature::Config;
const std::vector<Param<Config>>& params() {
  static const std::vector<Param<Config>> p = {
      tau_min_param(&Config::tau_min), tau_max_param(&Config::tau_max),
      param(&Config::kappa, "kappa",
            "u at which tau(s) is mid-range, in chained-error units (RMS "
            "over the policy's observation dims); no paper value")
          .above(0.0)};
  return p;
}
}  // namespace

Config ErtsPerStateTemperature::Config::from(const ParamSet& p) { return config_of(params(), p); }

ComponentInfo ErtsPerStateTemperature::info() {
  ComponentInfo i;
  i.role = "temperature";
  i.name = "erts_per_state";
  i.doc = "per-state ERTS: tau(s) = tau_min + (tau_max - tau_min) u(s) / (u(s) + kappa), u the "
          "uncertainty role's estimate of the world model's H-step chained error at s";
  i.schema = schema_of(params());
  i.needs = [](const ParamSet&) { return std::vector<std::string>{"uncertainty", "per_state"}; };
  i.check = [](const ParamSet& p) { check_tau_range(p, "temperature erts_per_state"); };
  return i;
}

ErtsPerStateTemperature::ErtsPerStateTemperature(const Config& c,
                                                 std::unique_ptr<DynamicsModel> world_model,
                                                 std::unique_ptr<StateUncertaintyNet> uncertainty)
    : c_(c),
      wm_(std::move(world_model)),
      un_(std::move(uncertainty)),
      tau_(tau_of_u(0.0, c.kappa, c.tau_min, c.tau_max)) {}

double ErtsPerStateTemperature::tau_at(std::span<const float> obs) {
  return tau_of_u(un_->u(obs), c_.kappa, c_.tau_min, c_.tau_max);
}

void ErtsPerStateTemperature::init(rng::Generator& model_rng) {
  wm_->init(model_rng);
  un_->init(model_rng);
}

void ErtsPerStateTemperature::observe_rollout(const RolloutTransitions& r,
                                              rng::Generator& model_rng) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  model_loss_ = wm_->train(r, model_rng);
  wm_->chained_errors(r, errs_);
  const auto t1 = clock::now();
  un_loss_ = un_->train(r.obs, errs_, model_rng);
  us_.resize(errs_.size());
  un_->infer(r.obs, us_);
  const auto t2 = clock::now();
  wall_wm_ = std::chrono::duration<double>(t1 - t0).count();
  wall_un_ = std::chrono::duration<double>(t2 - t1).count();
  const double n = static_cast<double>(errs_.size());
  double e = 0, u = 0, u2 = 0, t = 0, t2s = 0;
  for (std::size_t i = 0; i < errs_.size(); ++i) {
    e += errs_[i];
    u += us_[i];
    u2 += static_cast<double>(us_[i]) * us_[i];
    const double ta = tau_of_u(us_[i], c_.kappa, c_.tau_min, c_.tau_max);
    t += ta;
    t2s += ta * ta;
  }
  chained_ = e / n;
  u_mean_ = u / n;
  u_std_ = std::sqrt(std::max(0.0, u2 / n - u_mean_ * u_mean_));
  tau_mean_ = t / n;
  tau_std_ = std::sqrt(std::max(0.0, t2s / n - tau_mean_ * tau_mean_));
  tau_ = tau_mean_;
  observed_ = true;
}

void ErtsPerStateTemperature::log(TrialLog& log, double x) const {
  if (!observed_) return;
  log.series("model_loss").add(x, model_loss_);
  log.series("chained_error").add(x, chained_);
  log.series("uncertainty_loss").add(x, un_loss_);
  log.series("u_mean").add(x, u_mean_);
  log.series("u_std").add(x, u_std_);
  log.series("tau_s_mean").add(x, tau_mean_);
  log.series("tau_s_std").add(x, tau_std_);
  // Wall-clock (kept out of the digest by its wall_ prefix): the models' cost split
  // (bench/per_state_cost_bench.cpp, docs/performance.md).
  log.series("wall_world_model_s").add(x, wall_wm_);
  log.series("wall_uncertainty_s").add(x, wall_un_);
}

std::vector<double> ErtsPerStateTemperature::parameters() const {
  std::vector<double> out;
  for (float v : wm_->net().params()) out.push_back(v);
  for (float v : un_->net().params()) out.push_back(v);
  return out;
}

std::unique_ptr<Temperature> make_erts_per_state(const ParamSet& p, const BuildContext& ctx) {
  if (!ctx.config) throw BadInput("temperature erts_per_state: built without a trial config");
  // Its world model and uncertainty net come from the trial's own registry (ctx.registry).
  const Roles roles(ctx);
  const ComponentConfig* un = roles.find<StateUncertaintyNet>();
  if (!un)
    throw BadInput("temperature erts_per_state needs an 'uncertainty' role (e.g. uncertainty: "
                   "{type: state_uncertainty_net})");
  if (!roles.has<DynamicsModel>())
    throw BadInput(un->where + ": uncertainty " + un->type +
                   " needs a 'world_model' role (e.g. world_model: {type: dynamics})");
  return std::make_unique<ErtsPerStateTemperature>(ErtsPerStateTemperature::Config::from(p),
                                                   roles.make<DynamicsModel>(),
                                                   roles.make<StateUncertaintyNet>());
}

std::vector<double> ErtsPerStateTemperature::state() const {
  nn::FlatWriter w;
  wm_->save(w);
  un_->save(w);
  for (const double v : {tau_, observed_ ? 1.0 : 0.0, model_loss_, chained_, un_loss_, u_mean_, u_std_,
                         tau_mean_, tau_std_})
    w.put_scalar(v);
  return w.take();
}

void ErtsPerStateTemperature::set_state(std::span<const double> s) {
  nn::FlatReader r(s);
  wm_->load(r);
  un_->load(r);
  tau_ = r.get_scalar();
  observed_ = r.get_scalar() != 0;
  for (double* v : {&model_loss_, &chained_, &un_loss_, &u_mean_, &u_std_, &tau_mean_, &tau_std_})
    *v = r.get_scalar();
  r.done();
}

}  // namespace erts
