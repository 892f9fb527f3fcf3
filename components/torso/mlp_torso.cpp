#include "components/torso/mlp_torso.hpp"

#include <memory>
#include <stdexcept>

#include "core/config_fields.hpp"
#include "core/error.hpp"

namespace erts {

namespace {
const std::vector<Param<MlpTorso::Config>>& mlp_torso_params() {
  static const std::vector<Param<MlpTorso::Config>> p = {
      param(&MlpTorso::Config::width, "width",
            "units per hidden layer; default: SB3 net_arch [64, 64]")
          .at_least(1),
      param(&MlpTorso::Config::depth, "depth", "hidden layers; default: SB3 net_arch [64, 64]")
          .at_least(0),
      choice(&MlpTorso::Config::activation, "activation", nn::activation_choices(),
             "hidden activation; default relu (SB3 DQN, CleanRL dqn.py)"),
      param(&MlpTorso::Config::widths, "widths",
            "one width per hidden layer, in place of width and depth (CleanRL "
            "dqn.py's Q-network: [120, 84]); default: width x depth")
          .at_least(1)
          .not_in_id_at_default()};
  return p;
}
}  // namespace

MlpTorso::Config MlpTorso::Config::from(const ParamSet& p) {
  return config_of(mlp_torso_params(), p);
}

nn::MLPConfig MlpTorso::network(int in, int out) const {
  nn::MLPConfig m;
  m.in = in;
  m.out = out;
  m.width = config.width;
  m.depth = config.depth;
  m.activation = config.activation;
  m.widths.assign(config.widths.begin(), config.widths.end());
  // Orthogonal init with gain sqrt(2) on hidden layers and 1 on the head: CleanRL's
  // layer_init (nn::MLPConfig's defaults).
  return m;
}

ComponentInfo MlpTorso::info() {
  ComponentInfo i;
  i.role = "torso";
  i.name = "mlp";
  i.doc = "fully connected torso: depth layers of width units (orthogonal init, CleanRL)";
  i.schema = schema_of(mlp_torso_params());
  i.provides = [](const ParamSet&) { return std::vector<std::string>{std::string(kFeedForwardTorso)}; };
  i.check = [](const ParamSet& p) {
    if (!p.was_given("widths")) return;
    for (const char* k : {"width", "depth"})
      if (p.was_given(k))
        throw BadInput(p.where(k) + ": torso mlp: give either widths (" + p.where("widths") +
                       ") or width and depth, not both");
  };
  return i;
}

MlpTorso::MlpTorso() = default;

std::unique_ptr<FeedForwardNet> MlpTorso::feedforward(const NetRequest& request,
                                                      rng::Generator& init) const {
  const int in = request.obs_size();
  std::vector<nn::MLP<float>> nets;
  nets.reserve(request.heads.size());
  for (const NetRequest::Head& h : request.heads) {
    nn::MLPConfig m = network(in, h.out);
    m.output_gain = h.gain;
    nets.emplace_back(m, init);
  }
  return std::make_unique<MlpNet>(std::move(nets));
}

void MlpNet::forward(const nn::MatIn<float>& x) {
  outs_.clear();
  for (auto& n : nets_) outs_.push_back(&n.forward(x));
}

void MlpNet::backward(std::span<const Mat* const> d) {
  for (std::size_t k = 0; k < nets_.size() && k < d.size(); ++k)
    if (d[k]) nets_[k].backward(*d[k]);
}

void MlpNet::infer(const float* x, nn::Index n, std::span<float* const> outs) {
  for (std::size_t k = 0; k < nets_.size() && k < outs.size(); ++k)
    if (outs[k]) nets_[k].infer(x, n, outs[k]);
}

std::vector<std::span<float>> MlpNet::groups(bool grads) {
  std::vector<std::span<float>> g;
  for (auto& n : nets_) g.push_back(grads ? n.grads() : n.params());
  return g;
}

std::vector<std::span<const float>> MlpNet::drawn() const {
  std::vector<std::span<const float>> p;
  for (const auto& n : nets_) p.push_back(n.params());
  return p;
}

void MlpNet::zero_grad() {
  for (auto& n : nets_) n.zero_grad();
}

void MlpNet::copy_from(const FeedForwardNet& src) {
  const MlpNet& s = same_torso<MlpNet>(src);
  for (std::size_t k = 0; k < nets_.size(); ++k) nets_[k].copy_params_from(s.nets_[k]);
}

void MlpNet::polyak_from(const FeedForwardNet& src, double rho) {
  const MlpNet& s = same_torso<MlpNet>(src);
  for (std::size_t k = 0; k < nets_.size(); ++k) nets_[k].polyak_update(s.nets_[k], rho);
}

}  // namespace erts
