// The replay slot: a store of transitions (s, a, r, s', terminated) that an off-policy agent
// samples minibatches from.
//
// What an implementation must do:
//  - add() stores one transition in a ring of `capacity` slots (the oldest is overwritten once
//    full) and returns the slot it used;
//  - sample() fills a ReplayBatch of `batch` transitions drawn with the given generator (the
//    trial's Stream::replay) and must not allocate once `out` has been used at that size;
//    out.weight holds importance weights (all 1 for uniform sampling), out.index the slots,
//    out.serial which add() stored each, out.source the replay itself (TransitionRing::gather
//    fills serial);
//  - update_priorities() takes |TD error| per sampled slot (ignored by uniform replay);
//  - set_progress(p), p in [0, 1] through the budget, drives schedules (prioritized: beta).
// `terminated` is Gymnasium's terminated (a true end), never `truncated`: a time-limit cut
// still bootstraps from s'.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "components/nn/tensor.hpp"
#include "envs/rng/generator.hpp"
#include "components/role_of.hpp"

namespace erts {

class Replay;

struct ReplayBatch {
  nn::Matrix<float> obs, next_obs;  // obs_dim x B, one column per transition
  std::vector<int> action;
  std::vector<float> reward;
  std::vector<float> terminated;    // 1 where the episode truly ended at s'
  std::vector<float> weight;        // importance-sampling weights (uniform: 1)
  std::vector<std::int64_t> index;  // the slots sampled (for update_priorities)
  std::vector<std::int64_t> serial; // which add() stored each one (0, 1, ...): a slot's
                                    // transition changes when add() overwrites it
  const Replay* source = nullptr;   // the replay that filled it (null: built by hand)
  void resize(int obs_dim, int batch);
};

class Replay {
 public:
  virtual ~Replay() = default;
  virtual std::int64_t add(std::span<const float> obs, int action, double reward,
                           std::span<const float> next_obs, bool terminated) = 0;
  virtual std::int64_t size() const = 0;
  virtual std::int64_t capacity() const = 0;
  virtual void sample(int batch, rng::Generator& g, ReplayBatch& out) = 0;
  virtual void update_priorities(std::span<const std::int64_t> /*index*/,
                                 std::span<const double> /*abs_td*/) {}
  virtual void set_progress(double /*progress*/) {}
};

// The transitions themselves, as a ring; shared by the replay classes (one column per slot).
class TransitionRing {
 public:
  TransitionRing(int obs_dim, std::int64_t capacity);
  std::int64_t add(std::span<const float> obs, int action, double reward,
                   std::span<const float> next_obs, bool terminated);
  std::int64_t size() const { return size_; }
  std::int64_t capacity() const { return capacity_; }
  int obs_dim() const { return obs_dim_; }
  // Copy slot i into column / entry j of `out` (weight and index are the caller's).
  void gather(std::int64_t i, int j, ReplayBatch& out) const;

 private:
  int obs_dim_;
  std::int64_t capacity_;
  std::int64_t next_ = 0, size_ = 0;
  nn::Matrix<float> obs_, next_obs_;
  std::vector<int> action_;
  std::vector<float> reward_, terminated_;
  std::vector<std::int64_t> serial_;  // per slot: the add() count that stored it
  std::int64_t added_ = 0;
};

// What a replay that samples in proportion to priorities provides (ComponentInfo::provides); its
// parameters are then alpha, beta0 and eps (prioritized.hpp). An agent that samples units of its
// own rather than stored transitions (ppo: whole rollout units) reads them so, whichever
// component it is.
inline constexpr std::string_view kPrioritizedSampling = "priorities";

template <>
struct RoleOf<Replay> {
  static constexpr std::string_view name = "replay";
};

}  // namespace erts
