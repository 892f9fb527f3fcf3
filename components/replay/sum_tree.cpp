#include "components/replay/sum_tree.hpp"

#include <stdexcept>

namespace erts {

SumTree::SumTree(std::int64_t n) : n_(n), base_(1) {
  if (n <= 0) throw std::invalid_argument("SumTree: size must be positive");
  while (base_ < n) base_ *= 2;
  node_.assign(static_cast<std::size_t>(2 * base_), 0.0);
}

void SumTree::set(std::int64_t i, double value) {
  if (i < 0 || i >= n_) throw std::out_of_range("SumTree::set: leaf index out of range");
  if (!(value >= 0.0)) throw std::invalid_argument("SumTree::set: value must be >= 0");
  auto k = static_cast<std::size_t>(base_ + i);
  node_[k] = value;
  for (k /= 2; k >= 1; k /= 2) node_[k] = node_[2 * k] + node_[2 * k + 1];
}

std::int64_t SumTree::find(double mass) const {
  if (!(total() > 0.0)) throw std::logic_error("SumTree::find: total is zero");
  if (mass < 0.0) mass = 0.0;
  std::size_t k = 1;
  const auto base = static_cast<std::size_t>(base_);
  while (k < base) {
    const double left = node_[2 * k];
    if (mass < left) {
      k = 2 * k;
    } else {
      mass -= left;
      k = 2 * k + 1;
    }
  }
  auto i = static_cast<std::int64_t>(k - base);
  // mass >= total by rounding can walk right past the last positive leaf.
  while (i > 0 && (i >= n_ || get(i) <= 0.0)) --i;
  return i;
}

}  // namespace erts
