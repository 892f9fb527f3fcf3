// Finite-difference gradient checking for tests/nn: the fourth-order central difference
// (-f(2h) + 8f(h) - 8f(-h) + f(-2h)) / 12h in double, so truncation (O(h^4)) and rounding
// (O(eps/h)) both stay far below the 1e-6 relative tolerance the nn tests require.
#pragma once
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <span>
#include <string>

#include "components/nn/tensor.hpp"
#include "envs/rng/generator.hpp"

namespace erts::nn::testing {

inline constexpr double kRelTol = 1e-6;

inline double rel_err(double fd, double g) {
  return std::abs(fd - g) / std::max(1e-8, std::abs(fd) + std::abs(g));
}

inline double central_diff(double& x, const std::function<double()>& loss, double h = 1e-3) {
  const double x0 = x;
  x = x0 + 2 * h;
  const double f2 = loss();
  x = x0 + h;
  const double f1 = loss();
  x = x0 - h;
  const double fm1 = loss();
  x = x0 - 2 * h;
  const double fm2 = loss();
  x = x0;
  return (-f2 + 8 * f1 - 8 * fm1 + fm2) / (12 * h);
}

// Checks every coordinate of `analytic` against the finite difference of loss() in `vars`.
inline void expect_gradient(std::span<double> vars, std::span<const double> analytic,
                            const std::function<double()>& loss, const std::string& what) {
  ASSERT_EQ(vars.size(), analytic.size()) << what;
  double worst = 0;
  std::size_t worst_i = 0;
  int bad = 0;
  for (std::size_t i = 0; i < vars.size(); ++i) {
    const double fd = central_diff(vars[i], loss);
    const double e = rel_err(fd, analytic[i]);
    if (e > worst) worst = e, worst_i = i;
    if (!(e < kRelTol)) {
      if (++bad <= 5)
        ADD_FAILURE() << what << " [" << i << "]: fd " << fd << " analytic " << analytic[i]
                      << " rel err " << e;
    }
  }
  EXPECT_EQ(bad, 0) << what << ": worst rel err " << worst << " at " << worst_i;
}

inline Matrix<double> random_matrix(Index r, Index c, rng::Generator& g, double scale = 1.0) {
  Matrix<double> m(r, c);
  for (Index j = 0; j < c; ++j)
    for (Index i = 0; i < r; ++i) m(i, j) = scale * g.standard_normal();
  return m;
}

inline std::span<double> span_of(Matrix<double>& m) {
  return {m.data(), static_cast<std::size_t>(m.size())};
}

}  // namespace erts::nn::testing
