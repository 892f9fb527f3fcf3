#include "envs/rng/generator.hpp"

#include <random>
#include <stdexcept>

namespace erts::rng {

PCG64::PCG64(const SeedSequence& seq) {
  auto s = seq.generate_state_u64(4);
  u128 initstate = (static_cast<u128>(s[0]) << 64) | s[1];
  u128 initseq = (static_cast<u128>(s[2]) << 64) | s[3];
  // pcg_setseq_128_srandom_r
  state_.state = 0;
  state_.inc = (initseq << 1) | 1u;
  state_.state = state_.state * kMult + state_.inc;
  state_.state += initstate;
  state_.state = state_.state * kMult + state_.inc;
}

Generator Generator::from_entropy() {
  std::random_device rd;
  std::vector<std::uint32_t> e(4);
  for (auto& w : e) w = rd();
  return Generator(SeedSequence(e));
}

std::int64_t Generator::integers(std::int64_t low, std::int64_t high) {
  if (high <= low) throw std::invalid_argument("integers: high <= low");
  std::uint64_t rng = static_cast<std::uint64_t>(high) - static_cast<std::uint64_t>(low) - 1u;
  std::uint64_t off = static_cast<std::uint64_t>(low);
  if (rng == 0) return low;
  if (rng <= 0xffffffffULL) {
    if (rng == 0xffffffffULL) return static_cast<std::int64_t>(off + bg_.next_u32());
    // buffered_bounded_lemire_uint32
    const std::uint32_t rng_excl = static_cast<std::uint32_t>(rng) + 1u;
    std::uint64_t m = static_cast<std::uint64_t>(bg_.next_u32()) * rng_excl;
    std::uint32_t leftover = static_cast<std::uint32_t>(m & 0xffffffffu);
    if (leftover < rng_excl) {
      const std::uint32_t threshold = static_cast<std::uint32_t>(0xffffffffu - rng) % rng_excl;
      while (leftover < threshold) {
        m = static_cast<std::uint64_t>(bg_.next_u32()) * rng_excl;
        leftover = static_cast<std::uint32_t>(m & 0xffffffffu);
      }
    }
    return static_cast<std::int64_t>(off + (m >> 32));
  }
  if (rng == 0xffffffffffffffffULL) return static_cast<std::int64_t>(off + bg_.next_u64());
  // bounded_lemire_uint64
  const std::uint64_t rng_excl = rng + 1u;
  u128 m = static_cast<u128>(bg_.next_u64()) * rng_excl;
  std::uint64_t leftover = static_cast<std::uint64_t>(m);
  if (leftover < rng_excl) {
    const std::uint64_t threshold = (0xffffffffffffffffULL - rng) % rng_excl;
    while (leftover < threshold) {
      m = static_cast<u128>(bg_.next_u64()) * rng_excl;
      leftover = static_cast<std::uint64_t>(m);
    }
  }
  return static_cast<std::int64_t>(off + static_cast<std::uint64_t>(m >> 64));
}

double Generator::standard_normal() {
  if (has_gauss_) {
    has_gauss_ = false;
    return gauss_;
  }
  double x1, x2, r2;
  do {
    x1 = 2.0 * random() - 1.0;
    x2 = 2.0 * random() - 1.0;
    r2 = x1 * x1 + x2 * x2;
  } while (r2 >= 1.0 || r2 == 0.0);
  double f = std::sqrt(-2.0 * std::log(r2) / r2);
  gauss_ = f * x1;
  has_gauss_ = true;
  return f * x2;
}

}  // namespace erts::rng
