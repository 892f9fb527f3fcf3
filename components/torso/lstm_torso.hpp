// Torso `lstm`: one LSTM layer of `hidden` units between the observation and an agent's
// heads (recurrent PPO as CleanRL's ppo_atari_lstm.py: the state is reset at episode starts,
// stored at each rollout's start and recomputed through each rollout in the update). It builds
// a RecurrentNet (LstmNet), so only an agent with a recurrent path takes it (ppo); dqn and grpo,
// which need a feed-forward torso, refuse it before anything runs.
#pragma once
#include <optional>
#include <utility>
#include <vector>

#include "components/nn/lstm.hpp"
#include "components/torso/linear_heads.hpp"
#include "components/torso/recurrent_net.hpp"
#include "components/registry.hpp"
#include "components/torso/torso.hpp"

namespace erts {

struct LstmTorso final : Torso {
  struct Config {
    int hidden = 128;       // CleanRL ppo_atari_lstm.py: nn.LSTM(512, 128)
    int bptt = 0;           // truncated BPTT length in steps; 0: through the whole rollout
    bool shared_critic = true;  // actor and critic share the LSTM (CleanRL); false: one each
    bool operator==(const Config&) const = default;
    static Config from(const ParamSet& p);
  };
  static ComponentInfo info();
  LstmTorso();
  explicit LstmTorso(const Config& c) : config(c) {}
  std::unique_ptr<RecurrentNet> recurrent(const NetRequest& request,
                                          rng::Generator& init) const override;
  Config config;
  nn::LSTMConfig network(int in) const {
    return {.in = in, .hidden = config.hidden, .bptt_length = config.bptt};
  }
};

// Torso lstm's network: the LSTM and a linear layer per head on its hidden state (CleanRL's
// layer_init gains); with shared_critic false the last head (the value) reads an LSTM of its
// own. Drawn: the LSTM, the value's LSTM, then the heads in order. State parts: h and c, and
// hc and cc of the value's LSTM.
class LstmNet final : public RecurrentNet {
 public:
  LstmNet(nn::LSTM<float> lstm, std::optional<nn::LSTM<float>> own, LinearHeads heads)
      : lstm_(std::move(lstm)), own_(std::move(own)), heads_(std::move(heads)) {}
  nn::Index in() const override { return lstm_.in(); }
  int heads() const override { return static_cast<int>(heads_.size()); }
  std::vector<std::string> state_names() const override;
  nn::Index state_rows() const override { return lstm_.hidden(); }
  void step(const Mat& x, State& s, std::span<const std::uint8_t> reset,
            std::span<float* const> outs) override;
  const Vec& peek(std::span<const float> x, const State& s, nn::Index e, int head) override;
  const Vec& step_single(std::span<const float> x, State& s, int head) override;
  void forward(const Mat& x, nn::Index sequences, const State& s0,
               std::span<const std::uint8_t> resets) override;
  const Mat& out(int head) const override { return *outs_[static_cast<std::size_t>(head)]; }
  void backward(std::span<const Mat* const> d) override;
  std::vector<std::span<float>> groups(bool grads) override;
  std::vector<std::span<const float>> drawn() const override;
  void zero_grad() override;

 private:
  // Whether head k reads the value's own LSTM (state parts 2 and 3) rather than the shared one.
  bool own(std::size_t k) const { return own_ && k + 1 == heads_.size(); }
  nn::LSTM<float> lstm_;
  std::optional<nn::LSTM<float>> own_;
  LinearHeads heads_;
  std::vector<const Mat*> outs_;
  Mat dh_, dhk_, dh_own_;
  Vec th_, tc_;  // peek's copy of a state
};

}  // namespace erts
