// A trial's checkpoint state, described once. Each entry binds a key to the variable it is
// written from and read back into, so that saving and restoring are one list and cannot
// disagree (a key written but never read, read into another variable, or read in a different
// shape). An agent describes its state once, before training, then calls save(w) at a
// checkpoint and load(r) to resume:
//
//   nn::CheckpointState s;
//   s.add("ppo/env_steps", env_steps);          // an int64, an int, a double
//   s.add("net/0", actor.params());             // a fixed-size span: the stored size must match
//   s.add("ep_actions", actions);               // a vector: takes the stored size
//   s.add("rng/env", env_rng);                  // a generator's whole state
//   auto& ring = s.when([&] { return filled; });  // entries written, and read, only while true
//   s.add(save_fn, load_fn);                    // anything else (a replay to rebuild an env)
//
// Entries are written and read in the order they were added; a `when` condition is evaluated
// at that point, so on load it sees the values read before it.
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "components/nn/checkpoint.hpp"
#include "components/nn/tensor.hpp"
#include "envs/rng/generator.hpp"

namespace erts::nn {

class CheckpointState {
 public:
  using Save = std::function<void(CheckpointWriter&)>;
  using Load = std::function<void(const CheckpointReader&)>;

  void add(const std::string& key, std::int64_t& v);
  void add(const std::string& key, int& v);
  void add(const std::string& key, double& v);
  // Fixed size: the stored entry must have the span's size.
  void add(const std::string& key, std::span<float> v);
  void add(const std::string& key, std::span<double> v);
  // Variable size: the vector takes the stored size.
  void add(const std::string& key, std::vector<float>& v);
  void add(const std::string& key, std::vector<double>& v);
  // Stored as int64s; the vector keeps its size (the stored entry must have it).
  void add(const std::string& key, std::vector<std::uint8_t>& v);
  void add(const std::string& key, std::vector<int>& v);
  // A matrix's elements, column-major. rows < 0: the matrix keeps its shape (the stored size
  // must match); rows >= 0: it takes rows x (stored size / rows) (0 rows: empty).
  void add(const std::string& key, Matrix<float>& m, Index rows = -1);
  void add(const std::string& key, rng::Generator& g);
  // Anything else, as a pair of functions.
  void add(Save save, Load load);
  // Entries saved and loaded only while cond() is true.
  CheckpointState& when(std::function<bool()> cond);

  void save(CheckpointWriter& w) const;
  void load(const CheckpointReader& r) const;

 private:
  struct Entry {
    Save save;
    Load load;
    std::function<bool()> cond;              // a `when` group (entries in `group`) if set
    std::unique_ptr<CheckpointState> group;
  };
  std::vector<Entry> entries_;
};

}  // namespace erts::nn
