// envs/classic/numpy_math.hpp against values printed by numpy 1.24.2 (Debian 12's python3-numpy,
// AVX512_SKX machine: np.sin / np.cos on np.float64 scalars, i.e. SVML). Most of these
// arguments are ones where numpy and glibc disagree in the last bit, so libm cannot pass.
#include <gtest/gtest.h>

#include <cmath>

#include "envs/classic/numpy_math.hpp"

namespace {
namespace np = erts::envs::classic::np;

struct Vec {
  double x, sin, cos;
};
const Vec kNumpy[] = {
    {0x1.92b96a023af34p-4, 0x1.921362be9655cp-4, 0x1.fd86f7c5fdd8dp-1},
    {0x1.8c24d0496d960p-3, 0x1.89ad9a231e857p-3, 0x1.f6739b165cbcfp-1},
    {0x1.e3a527c09a7fcp-3, 0x1.df2988f8dab2ap-3, 0x1.f1ca11d051342p-1},
    {0x1.6a748cbc921aep-2, 0x1.62ef1ade9c628p-2, 0x1.e042816abf690p-1},
    {0x1.890cc152560a0p-3, 0x1.86a43341d32c8p-3, 0x1.f69985c2897c6p-1},
    {0x1.59f7f89cad13ap-2, 0x1.536c90cdf958fp-2, 0x1.e30dff6dfecb3p-1},
    {-0x1.2d6fc88cc5abbp+5, 0x1.3ff5fe50b52c6p-6, 0x1.ffe700f4090bep-1},
    {-0x1.6006261ec5e70p+1, -0x1.86a4ab7457144p-2, -0x1.d9478be2e5dbfp-1},
    {0x1.1bbf9083ec992p+5, -0x1.948bafe6a251ep-1, -0x1.39d37aa3a6c8dp-1},
    {0x1.7d5ff69097d14p+3, -0x1.35349ae317542p-1, 0x1.9816933a9fad1p-1},
    {0x1.0093895c8c50ap+5, 0x1.385757c4832ebp-1, 0x1.95b17698a84fcp-1},
    {-0x1.ef18ab6483584p+4, 0x1.d1f2df2ef3079p-2, 0x1.c7ec9d89f1231p-1},
};

TEST(NumpyMath, SinCosBitExactWithNumpy) {
  int differs_from_libm = 0;
  for (const auto& v : kNumpy) {
    EXPECT_EQ(np::sin(v.x), v.sin) << std::hexfloat << v.x;
    EXPECT_EQ(np::cos(v.x), v.cos) << std::hexfloat << v.x;
    differs_from_libm += (std::sin(v.x) != v.sin) + (std::cos(v.x) != v.cos);
  }
  EXPECT_GT(differs_from_libm, 0);  // the table does exercise the difference
}

TEST(NumpyMath, CloseToLibmEverywhere) {
  for (int i = -100000; i <= 100000; ++i) {
    const double x = i * 1e-3;
    ASSERT_NEAR(np::sin(x), std::sin(x), 4e-16 * std::max(1.0, std::fabs(x))) << x;
    ASSERT_NEAR(np::cos(x), std::cos(x), 4e-16 * std::max(1.0, std::fabs(x))) << x;
  }
  EXPECT_EQ(np::cos(0.0), 1.0);
  EXPECT_EQ(np::sin(0.0), 0.0);
  EXPECT_TRUE(std::isnan(np::sin(NAN)));
  EXPECT_EQ(np::sin(1e30), std::sin(1e30));  // long-reduction range: libm
}

TEST(NumpyMath, Pow2IsLibmPow) {
  // numpy's float64 scalar ** 2 is libm pow, which is not always x * x.
  int differ = 0;
  for (int i = 1; i < 200000; ++i) {
    const double x = i * 1.2345e-5;
    volatile double two = 2.0;
    EXPECT_EQ(np::pow2(x), std::pow(x, two));
    differ += np::pow2(x) != x * x;
  }
  EXPECT_LT(differ, 2000);
}

}  // namespace
