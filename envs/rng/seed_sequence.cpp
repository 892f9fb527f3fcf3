#include "envs/rng/seed_sequence.hpp"

namespace erts::rng {
namespace {
// Constants of numpy/random/bit_generator.pyx.
constexpr std::uint32_t INIT_A = 0x43b0d7e5;
constexpr std::uint32_t MULT_A = 0x931e8875;
constexpr std::uint32_t INIT_B = 0x8b51f9dd;
constexpr std::uint32_t MULT_B = 0x58f38ded;
constexpr std::uint32_t MIX_MULT_L = 0xca01f9dd;
constexpr std::uint32_t MIX_MULT_R = 0x4973f715;
constexpr int XSHIFT = 16;

std::uint32_t hashmix(std::uint32_t value, std::uint32_t& hash_const) {
  value ^= hash_const;
  hash_const *= MULT_A;
  value *= hash_const;
  value ^= value >> XSHIFT;
  return value;
}
std::uint32_t mix(std::uint32_t x, std::uint32_t y) {
  std::uint32_t result = MIX_MULT_L * x - MIX_MULT_R * y;
  result ^= result >> XSHIFT;
  return result;
}
std::vector<std::uint32_t> words_of(std::uint64_t v) {
  // _coerce_to_uint32_array: 0 -> [0]; otherwise the 32-bit words, least significant first.
  std::vector<std::uint32_t> w;
  if (v == 0) return {0};
  while (v) {
    w.push_back(static_cast<std::uint32_t>(v & 0xffffffffu));
    v >>= 32;
  }
  return w;
}
}  // namespace

SeedSequence::SeedSequence(std::vector<std::uint32_t> entropy, std::vector<std::uint32_t> spawn_key)
    : entropy_(std::move(entropy)), spawn_key_(std::move(spawn_key)) {
  if (entropy_.empty()) entropy_ = {0};
  mix_entropy();
}

SeedSequence::SeedSequence(std::uint64_t seed, std::vector<std::uint32_t> spawn_key)
    : SeedSequence(words_of(seed), std::move(spawn_key)) {}

void SeedSequence::mix_entropy() {
  // get_assembled_entropy: pad the run entropy to the pool size when a spawn key follows.
  std::vector<std::uint32_t> e = entropy_;
  if (!spawn_key_.empty() && e.size() < kPoolSize) e.resize(kPoolSize, 0);
  e.insert(e.end(), spawn_key_.begin(), spawn_key_.end());

  std::uint32_t hash_const = INIT_A;
  for (std::uint32_t i = 0; i < kPoolSize; ++i)
    pool_[i] = hashmix(i < e.size() ? e[i] : 0u, hash_const);
  for (std::uint32_t src = 0; src < kPoolSize; ++src)
    for (std::uint32_t dst = 0; dst < kPoolSize; ++dst)
      if (src != dst) pool_[dst] = mix(pool_[dst], hashmix(pool_[src], hash_const));
  for (std::size_t src = kPoolSize; src < e.size(); ++src)
    for (std::uint32_t dst = 0; dst < kPoolSize; ++dst)
      pool_[dst] = mix(pool_[dst], hashmix(e[src], hash_const));
}

std::vector<std::uint32_t> SeedSequence::generate_state_u32(std::size_t n_words) const {
  std::vector<std::uint32_t> state(n_words);
  std::uint32_t hash_const = INIT_B;
  for (std::size_t i = 0; i < n_words; ++i) {
    std::uint32_t v = pool_[i % kPoolSize];
    v ^= hash_const;
    hash_const *= MULT_B;
    v *= hash_const;
    v ^= v >> XSHIFT;
    state[i] = v;
  }
  return state;
}

std::vector<std::uint64_t> SeedSequence::generate_state_u64(std::size_t n_words) const {
  auto w = generate_state_u32(2 * n_words);
  std::vector<std::uint64_t> out(n_words);
  for (std::size_t i = 0; i < n_words; ++i)
    out[i] = static_cast<std::uint64_t>(w[2 * i]) | (static_cast<std::uint64_t>(w[2 * i + 1]) << 32);
  return out;
}

SeedSequence SeedSequence::child(std::uint32_t i) const {
  std::vector<std::uint32_t> key = spawn_key_;
  key.push_back(i);
  return SeedSequence(entropy_, std::move(key));
}

std::vector<SeedSequence> SeedSequence::spawn(std::size_t n) {
  std::vector<SeedSequence> out;
  for (std::size_t i = 0; i < n; ++i) out.push_back(child(n_children_spawned_ + static_cast<std::uint32_t>(i)));
  n_children_spawned_ += static_cast<std::uint32_t>(n);
  return out;
}

}  // namespace erts::rng
