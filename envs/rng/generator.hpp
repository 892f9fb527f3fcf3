// numpy's PCG64 bit generator and the Generator methods Gymnasium's envs use, bit-compatible
// with np.random.default_rng(seed) (numpy 1.24: random/_pcg64.pyx, src/pcg64, distributions.c).
// Hot paths are inline: an env step draws from here.
#pragma once
#include <cmath>
#include <cstdint>
#include <cstring>
#include <span>
#include <stdexcept>
#include <vector>
#include <limits>

#include "envs/rng/seed_sequence.hpp"

namespace erts::rng {

__extension__ typedef unsigned __int128 u128;  // __extension__: -Wpedantic accepts it

class PCG64 {
 public:
  struct State {
    u128 state = 0, inc = 0;
    bool has_uint32 = false;
    std::uint32_t uinteger = 0;
  };
  // PCG64(seed_seq): state words from generate_state(4, uint64), then pcg_setseq_128_srandom.
  explicit PCG64(const SeedSequence& seq);

  std::uint64_t next_u64() {
    state_.state = state_.state * kMult + state_.inc;
    // XSL-RR output of the new state (numpy's pcg64 steps first, then outputs).
    std::uint64_t hi = static_cast<std::uint64_t>(state_.state >> 64);
    std::uint64_t lo = static_cast<std::uint64_t>(state_.state);
    unsigned rot = static_cast<unsigned>(hi >> 58);
    std::uint64_t x = hi ^ lo;
    return (x >> rot) | (x << ((64u - rot) & 63u));
  }
  // numpy's pcg64_next32: the low half of a 64-bit output first, the high half buffered.
  std::uint32_t next_u32() {
    if (state_.has_uint32) {
      state_.has_uint32 = false;
      return state_.uinteger;
    }
    std::uint64_t n = next_u64();
    state_.has_uint32 = true;
    state_.uinteger = static_cast<std::uint32_t>(n >> 32);
    return static_cast<std::uint32_t>(n & 0xffffffffu);
  }
  double next_double() { return static_cast<double>(next_u64() >> 11) * (1.0 / 9007199254740992.0); }

  const State& state() const { return state_; }
  void set_state(const State& s) { state_ = s; }

 private:
  static constexpr u128 kMult =
      (static_cast<u128>(2549297995355413924ULL) << 64) | 4865540595714422341ULL;
  State state_;
};

class Generator {
 public:
  explicit Generator(std::uint64_t seed) : bg_(SeedSequence(seed)) {}  // default_rng(seed)
  explicit Generator(const SeedSequence& seq) : bg_(seq) {}
  static Generator from_entropy();  // default_rng(): OS entropy

  double random() { return bg_.next_double(); }  // [0, 1)
  // numpy: low + (high - low) * random()
  double uniform(double low, double high) { return low + (high - low) * bg_.next_double(); }
  // integers(low, high) with dtype int64, endpoint=False: Lemire's bounded method, 32-bit draws
  // for ranges below 2**32 (consuming buffered halves), 64-bit draws otherwise.
  std::int64_t integers(std::int64_t low, std::int64_t high);
  // Standard normal (numpy's ziggurat is not reproduced; Box-Muller-free polar method on
  // random()). For policies only: no env draws Gaussians.
  double standard_normal();
  double normal(double mean, double stddev) { return mean + stddev * standard_normal(); }

  PCG64& bit_generator() { return bg_; }

  // The whole state as 8 int64 words (checkpoints): PCG64's state and increment (hi, lo), its
  // buffered 32-bit half, and the cached Gaussian; load() restores it exactly.
  std::vector<std::int64_t> save() const {
    const PCG64::State& s = bg_.state();
    std::int64_t g = 0;
    static_assert(sizeof g == sizeof gauss_);
    std::memcpy(&g, &gauss_, sizeof g);
    return {static_cast<std::int64_t>(static_cast<std::uint64_t>(s.state >> 64)),
            static_cast<std::int64_t>(static_cast<std::uint64_t>(s.state)),
            static_cast<std::int64_t>(static_cast<std::uint64_t>(s.inc >> 64)),
            static_cast<std::int64_t>(static_cast<std::uint64_t>(s.inc)),
            s.has_uint32 ? 1 : 0, static_cast<std::int64_t>(s.uinteger), has_gauss_ ? 1 : 0, g};
  }
  void load(std::span<const std::int64_t> w) {
    if (w.size() != 8) throw std::invalid_argument("Generator::load: 8 words expected");
    auto u = [&](std::size_t i) { return static_cast<u128>(static_cast<std::uint64_t>(w[i])); };
    PCG64::State s;
    s.state = (u(0) << 64) | u(1);
    s.inc = (u(2) << 64) | u(3);
    s.has_uint32 = w[4] != 0;
    s.uinteger = static_cast<std::uint32_t>(w[5]);
    bg_.set_state(s);
    has_gauss_ = w[6] != 0;
    std::memcpy(&gauss_, &w[7], sizeof gauss_);
  }

 private:
  PCG64 bg_;
  bool has_gauss_ = false;
  double gauss_ = 0.0;
};

}  // namespace erts::rng
