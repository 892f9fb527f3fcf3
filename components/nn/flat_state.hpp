// Flat checkpoint state: a component's whole state as one vector of doubles (every float and
// integer it holds is exact in a double), written and read back in the same order.
//   erts::nn::FlatWriter w; w.put(net.params()); w.put(count); auto v = w.take();
//   erts::nn::FlatReader r(v); r.get(net.params()); count = r.get_int(); r.done();
#pragma once
#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

namespace erts::nn {

class FlatWriter {
 public:
  template <class T>
  void put(std::span<const T> s) {
    v_.push_back(static_cast<double>(s.size()));
    for (const T& x : s) v_.push_back(static_cast<double>(x));
  }
  template <class T>
  void put(std::span<T> s) { put(std::span<const T>(s.data(), s.size())); }
  void put_scalar(double x) { v_.push_back(x); }
  std::vector<double> take() { return std::move(v_); }

 private:
  std::vector<double> v_;
};

class FlatReader {
 public:
  explicit FlatReader(std::span<const double> v) : v_(v) {}
  template <class T>
  void get(std::span<T> out) {
    const auto n = static_cast<std::size_t>(next());
    if (n != out.size()) throw std::invalid_argument("checkpoint state: a block has another size");
    for (auto& x : out) x = static_cast<T>(next());
  }
  // A block of any size (a buffer that grows): resized to what was saved.
  template <class T>
  void get_vector(std::vector<T>& out) {
    out.resize(static_cast<std::size_t>(next()));
    for (auto& x : out) x = static_cast<T>(next());
  }
  double get_scalar() { return next(); }
  std::int64_t get_int() { return static_cast<std::int64_t>(next()); }
  void done() const {
    if (i_ != v_.size()) throw std::invalid_argument("checkpoint state: trailing values");
  }

 private:
  double next() {
    if (i_ >= v_.size()) throw std::invalid_argument("checkpoint state: too short");
    return v_[i_++];
  }
  std::span<const double> v_;
  std::size_t i_ = 0;
};

}  // namespace erts::nn
