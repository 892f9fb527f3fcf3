// A sum-tree over `n` non-negative leaf values (Schaul et al. 2016, Appendix B.2.1): set a
// leaf in O(log n), the total in O(1), and find the leaf where a prefix sum falls in O(log n).
// Internal nodes are recomputed from their two children on every set(), so sums never drift
// (no running += / -=), and the result depends only on the current leaf values.
#pragma once
#include <cstdint>
#include <vector>

namespace erts {

class SumTree {
 public:
  explicit SumTree(std::int64_t n);

  std::int64_t size() const { return n_; }
  double total() const { return node_[1]; }
  double get(std::int64_t i) const { return node_[static_cast<std::size_t>(base_ + i)]; }
  void set(std::int64_t i, double value);
  // The leaf i with prefix(i) <= mass < prefix(i) + value(i), prefix(i) the sum of leaves
  // before i. mass is clamped into [0, total); a leaf of value 0 is never returned while the
  // total is positive (rounding at the right edge falls back to the last positive leaf).
  std::int64_t find(double mass) const;

 private:
  std::int64_t n_, base_;     // base_: number of internal slots (a power of two), leaves after
  std::vector<double> node_;  // node_[1] the root; children of k are 2k, 2k+1
};

}  // namespace erts
