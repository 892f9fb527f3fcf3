// Uncertainty `state_uncertainty_net` (role uncertainty; needs "world_model", provides
// "uncertainty"): an MLP u(s) >= 0 regressing the world model's H-step chained prediction
// error e_t (components/world_model/dynamics.hpp) from the state alone, so that a per-state
// temperature has u(s) at acting time without rolling the model forward.
//
//   u(s) = softplus(z(s)),  z an MLP s -> 1 (orthogonal init, zero biases)
//   L = 1/B sum_j (u(s_j) - e_j)^2,   dL/dz_j = 2 (u_j - e_j) sigmoid(z_j) / B
// The softplus keeps u non-negative (Eq. 1 needs u >= 0) while the loss stays a plain squared
// error in the error's own units, so u estimates E[e | s] (regressing log e would estimate its
// geometric mean, below the mean, and shift Eq. 1's kappa).
//
// Training (each rollout): `epochs` shuffled passes over the rollout's states (s_t, e_t) in
// minibatches of `batch_size`, one Adam step each (nn::TrainedMLP::fit_passes). Only the
// current rollout: its targets come from the world model as it is now. Before the first
// rollout u(s) is what the freshly initialised net outputs (softplus of a small random z:
// about 0.7 near s = 0).
#pragma once
#include "components/nn/flat_state.hpp"
#include <cmath>
#include <span>
#include <vector>

#include "components/nn/mlp.hpp"
#include "components/nn/trained_mlp.hpp"
#include "components/registry.hpp"

namespace erts {

class StateUncertaintyNet {
 public:
  struct Config {
    int width = 64;  // a 64x64 net like the policy's (SB3/CleanRL net_arch)
    int depth = 2;
    nn::Activation activation = nn::Activation::relu;
    double lr = 1e-3;  // Adam's default
    int epochs = 2;
    int batch_size = 256;
    bool operator==(const Config&) const = default;
    static Config from(const ParamSet& p);
  };
  static ComponentInfo info();

  StateUncertaintyNet(const Config& c, int obs_dim);

  const Config& config() const { return c_; }
  nn::MLP<float>& net() { return mlp_.net(); }
  const nn::MLP<float>& net() const { return mlp_.net(); }

  void init(rng::Generator& g);
  // Checkpoints: the network and Adam.
  void save(nn::FlatWriter& w) const;
  void load(nn::FlatReader& r);
  // Trains on n states (obs_dim x n, column-major) and their targets; returns the mean loss.
  double train(std::span<const float> states, std::span<const float> targets, rng::Generator& g);
  // u(s) for one state (no heap allocation).
  double u(std::span<const float> s);
  // u for n states into out (size n).
  void infer(std::span<const float> states, std::span<float> out);

  static double softplus(double z) { return z > 20 ? z : std::log1p(std::exp(z)); }
  static double sigmoid(double z) { return 1.0 / (1.0 + std::exp(-z)); }
  // The loss L of outputs z (1 x B) against targets e, and dL/dz into grad when given.
  template <class T>
  static double loss(const nn::Matrix<T>& z, std::span<const T> targets, nn::Matrix<T>* grad) {
    const auto B = z.cols();
    if (grad) grad->resize(1, B);
    double l = 0;
    for (nn::Index j = 0; j < B; ++j) {
      const double zj = static_cast<double>(z(0, j)), u = softplus(zj);
      const double e = u - static_cast<double>(targets[static_cast<std::size_t>(j)]);
      l += e * e;
      if (grad) (*grad)(0, j) = static_cast<T>(2.0 * e * sigmoid(zj) / static_cast<double>(B));
    }
    return l / static_cast<double>(B);
  }

 private:
  Config c_;
  int d_;
  nn::TrainedMLP mlp_;
  std::vector<float> bt_, z_;
};

void register_uncertainties(ComponentRegistry& reg);

template <>
struct RoleOf<StateUncertaintyNet> {
  static constexpr std::string_view name = "uncertainty";
};

}  // namespace erts
