// numpy's SeedSequence (numpy/random/bit_generator.pyx, numpy 1.24), bit for bit: the entropy
// pool hash of M.E. O'Neill's seed_seq proposal, spawn keys, generate_state.
#pragma once
#include <cstdint>
#include <vector>

namespace erts::rng {

class SeedSequence {
 public:
  static constexpr std::uint32_t kPoolSize = 4;

  // SeedSequence(entropy, spawn_key=spawn_key). entropy is a non-negative integer given as its
  // 32-bit words, least significant first (numpy's _coerce_to_uint32_array).
  explicit SeedSequence(std::vector<std::uint32_t> entropy,
                        std::vector<std::uint32_t> spawn_key = {});
  // SeedSequence(seed) for a Python int seed below 2**64.
  explicit SeedSequence(std::uint64_t seed, std::vector<std::uint32_t> spawn_key = {});

  std::vector<std::uint32_t> generate_state_u32(std::size_t n_words) const;
  std::vector<std::uint64_t> generate_state_u64(std::size_t n_words) const;

  // numpy's spawn(n): children with spawn_key + (n_children_spawned + i,); advances the count.
  std::vector<SeedSequence> spawn(std::size_t n);
  // The child spawn(...) would give as its i-th ever: spawn_key + (i,). Does not advance.
  SeedSequence child(std::uint32_t i) const;

  const std::vector<std::uint32_t>& entropy() const { return entropy_; }
  const std::vector<std::uint32_t>& spawn_key() const { return spawn_key_; }
  const std::uint32_t* pool() const { return pool_; }

 private:
  void mix_entropy();
  std::vector<std::uint32_t> entropy_;
  std::vector<std::uint32_t> spawn_key_;
  std::uint32_t n_children_spawned_ = 0;
  std::uint32_t pool_[kPoolSize] = {};
};

}  // namespace erts::rng
