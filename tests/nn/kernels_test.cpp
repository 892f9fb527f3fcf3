// The affine kernels' contract (components/nn/kernels.hpp): every element is init + the k
// products summed left to right with one rounding per multiply and per add, whatever the
// instruction set, the batch size or the column's place in the batch. Checked bit for bit
// against a scalar loop written here, for every ISA this CPU supports (SSE2 always; AVX2 and
// AVX-512 where present), float and double, shapes with and without vector remainders.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "components/nn/adam.hpp"
#include "components/nn/kernels.hpp"
#include "components/nn/lstm.hpp"
#include "components/nn/mlp.hpp"
#include "envs/rng/generator.hpp"

namespace {
using namespace erts::nn;
using kernel::GemmInit;
using kernel::Idx;
using kernel::Isa;

// volatile keeps the compiler from contracting or reordering the reference's arithmetic
template <class T>
T mul_add(T acc, T a, T b) {
  volatile T prod = a * b;
  volatile T sum = acc + prod;
  return sum;
}

template <class T>
std::vector<T> reference(Idx m, Idx n, Idx k, const std::vector<T>& a, Idx lda,
                         const std::vector<T>& b, Idx b_rs, Idx b_cs, std::vector<T> c, Idx ldc,
                         GemmInit init, const std::vector<T>& bias) {
  for (Idx j = 0; j < n; ++j)
    for (Idx i = 0; i < m; ++i) {
      T acc = init == GemmInit::zero ? T(0) : init == GemmInit::bias ? bias[i] : c[i + j * ldc];
      for (Idx p = 0; p < k; ++p) acc = mul_add(acc, a[i + p * lda], b[p * b_rs + j * b_cs]);
      c[i + j * ldc] = acc;
    }
  return c;
}

template <class T>
bool same_bits(const std::vector<T>& x, const std::vector<T>& y) {
  return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(T)) == 0;
}

std::vector<Isa> supported_isas() {
  std::vector<Isa> out;
  for (Isa isa : {Isa::sse2, Isa::avx2, Isa::avx512})
    if (kernel::isa_supported(isa)) out.push_back(isa);
  return out;
}

struct IsaGuard {
  Isa saved = kernel::active_isa();
  ~IsaGuard() { kernel::set_isa(saved); }
};

template <class T>
void check_all_shapes() {
  IsaGuard guard;
  std::mt19937_64 gen(12345);
  std::normal_distribution<double> nd(0.0, 1.0);
  auto fill = [&](std::size_t n) {
    std::vector<T> v(n);
    for (T& x : v) x = static_cast<T>(nd(gen));
    return v;
  };
  int cases = 0;
  for (Idx m : {1, 2, 3, 5, 8, 16, 17, 31, 64, 65, 130, 259})
    for (Idx n : {1, 2, 3, 4, 5, 6, 7, 9, 64})
      for (Idx k : {0, 1, 4, 7, 64})
        for (bool transposed_b : {false, true})
          for (GemmInit init : {GemmInit::zero, GemmInit::accumulate, GemmInit::bias}) {
            const Idx lda = m + 3, ldc = m + 1;
            // B(p, j): k x n stored column-major (b_rs 1) or as its transpose (b_cs 1)
            const Idx ldb = transposed_b ? n + 2 : k + 2;
            const Idx b_rs = transposed_b ? ldb : 1, b_cs = transposed_b ? 1 : ldb;
            const auto a = fill(static_cast<std::size_t>(lda * std::max<Idx>(k, 1)));
            const auto b = fill(static_cast<std::size_t>(transposed_b ? ldb * std::max<Idx>(k, 1)
                                                                      : ldb * n));
            const auto c0 = fill(static_cast<std::size_t>(ldc * n));
            const auto bias = fill(static_cast<std::size_t>(m));
            const auto want = reference<T>(m, n, k, a, lda, b, b_rs, b_cs, c0, ldc, init, bias);
            for (Isa isa : supported_isas()) {
              kernel::set_isa(isa);
              std::vector<T> c = c0;
              kernel::gemm(m, n, k, a.data(), lda, b.data(), b_rs, b_cs, c.data(), ldc, init,
                           bias.data());
              ASSERT_TRUE(same_bits(c, want))
                  << kernel::isa_name(isa) << " m=" << m << " n=" << n << " k=" << k
                  << " transposed_b=" << transposed_b << " init=" << static_cast<int>(init);
            }
            ++cases;
          }
  EXPECT_EQ(cases, 12 * 9 * 5 * 2 * 3);
}

TEST(Gemm, FloatEveryIsaEqualsTheScalarOrderBitForBit) { check_all_shapes<float>(); }
TEST(Gemm, DoubleEveryIsaEqualsTheScalarOrderBitForBit) { check_all_shapes<double>(); }

TEST(Gemm, ReportsWhichIsaItUses) {
  const auto isas = supported_isas();
  ASSERT_FALSE(isas.empty());
  EXPECT_EQ(isas.front(), Isa::sse2);
  if (std::getenv("ERTS_NN_ISA") == nullptr) {
    EXPECT_EQ(kernel::active_isa(), isas.back()) << "the widest supported ISA is the default";
  }
  std::printf("gemm kernel in use: %s\n", std::string(kernel::isa_name(kernel::active_isa())).c_str());
}

// A network's output for one observation is the same bits alone (forward_single, as when
// acting), in a batch at any position (forward, as in an update) and on any ISA.
TEST(Gemm, MlpColumnIsTheSameAloneInAnyBatchAndOnAnyIsa) {
  IsaGuard guard;
  erts::rng::Generator init(7);
  MLPConfig cfg{.in = 5, .out = 3, .width = 37, .depth = 2, .activation = Activation::tanh};
  MLP<float> net(cfg, init);
  std::mt19937_64 gen(3);
  std::normal_distribution<float> nd(0.0f, 1.0f);
  Matrix<float> x(5, 13);
  for (Idx i = 0; i < x.size(); ++i) x.data()[i] = nd(gen);

  std::vector<std::vector<float>> first;  // per column, from the first ISA
  for (Isa isa : supported_isas()) {
    kernel::set_isa(isa);
    const Matrix<float> batch = net.forward(x);
    for (Idx j = 0; j < x.cols(); ++j) {
      const std::vector<float> obs(x.col(j).data(), x.col(j).data() + 5);
      const Vector<float>& single = net.forward_single(std::span<const float>(obs));
      const std::vector<float> s(single.data(), single.data() + 3);
      const std::vector<float> bcol(batch.col(j).data(), batch.col(j).data() + 3);
      EXPECT_TRUE(same_bits(s, bcol)) << kernel::isa_name(isa) << " column " << j;
      const Matrix<float> alone = net.forward(x.col(j));
      const std::vector<float> acol(alone.data(), alone.data() + 3);
      EXPECT_TRUE(same_bits(acol, bcol)) << kernel::isa_name(isa) << " column " << j;
      if (first.size() < static_cast<std::size_t>(x.cols())) {
        first.push_back(bcol);
      } else {
        EXPECT_TRUE(same_bits(first[static_cast<std::size_t>(j)], bcol))
            << kernel::isa_name(isa) << " differs from sse2 at column " << j;
      }
    }
  }
}

TEST(Gemm, RefusesAnIsaTheCpuLacks) {
  IsaGuard guard;
  for (Isa isa : {Isa::sse2, Isa::avx2, Isa::avx512})
    if (!kernel::isa_supported(isa)) {
      EXPECT_THROW(kernel::set_isa(isa), std::invalid_argument);
    }
  EXPECT_NO_THROW(kernel::set_isa(Isa::sse2));
}

}  // namespace

namespace {

// infer() (the target network's path) gives forward()'s bits, for any n, both activations.
TEST(Kernels, MlpInferEqualsForwardColumns) {
  for (Activation act : {Activation::relu, Activation::tanh}) {
    erts::rng::Generator init(11);
    MLPConfig cfg{.in = 4, .out = 2, .width = 64, .depth = 2, .activation = act};
    MLP<float> net(cfg, init);
    std::mt19937_64 gen(5);
    std::normal_distribution<float> nd(0.0f, 1.0f);
    for (Idx n : {1, 3, 17, 64}) {
      Matrix<float> x(4, n);
      for (Idx i = 0; i < x.size(); ++i) x.data()[i] = nd(gen);
      const Matrix<float> want = net.forward(x);
      std::vector<float> got(static_cast<std::size_t>(2 * n));
      net.infer(x.data(), n, got.data());
      EXPECT_EQ(std::memcmp(got.data(), want.data(), got.size() * sizeof(float)), 0)
          << "n=" << n << " activation=" << static_cast<int>(act);
    }
  }
}

// Adam's update, the gradient norm and its clipping: the same bits on every ISA, and the norm
// is the documented eight-partial-sum order.
// The float tanh kernel gives Eigen's bits (the build's `array().tanh()`, which the networks
// used before it) on every ISA: random values over the approximation's whole range, the
// boundaries of its branches, and the special values.
TEST(Kernels, TanhIsEigensFloatTanhBitForBitOnEveryIsa) {
  IsaGuard guard;
  std::mt19937_64 gen(21);
  std::vector<float> x;
  for (float scale : {1e-5f, 4e-4f, 0.1f, 1.0f, 3.0f, 8.0f, 100.0f}) {
    std::uniform_real_distribution<float> ud(-scale, scale);
    for (int i = 0; i < 20000; ++i) x.push_back(ud(gen));
  }
  const float c = 7.90531110763549805f;
  for (float v : {0.0f, -0.0f, 0.0004f, -0.0004f, std::nextafter(0.0004f, 0.0f), c, -c,
                  std::nextafter(c, 10.0f), std::nextafter(c, 0.0f), 1e-42f, -1e-42f,
                  std::numeric_limits<float>::max(), -std::numeric_limits<float>::max(),
                  std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
                  std::numeric_limits<float>::quiet_NaN()})
    x.push_back(v);
  x.push_back(1.0f);  // an odd length: Eigen's last values take its scalar path
  Eigen::ArrayXf want = Eigen::Map<const Eigen::ArrayXf>(x.data(), static_cast<Index>(x.size()));
  want = want.tanh();
  for (Isa isa : supported_isas()) {
    kernel::set_isa(isa);
    std::vector<float> got = x;
    kernel::tanh(static_cast<Idx>(got.size()), got.data());
    std::size_t differ = 0;
    for (std::size_t i = 0; i < x.size(); ++i)
      differ += std::memcmp(&got[i], &want[static_cast<Index>(i)], sizeof(float)) != 0;
    EXPECT_EQ(differ, 0u) << kernel::isa_name(isa) << ": of " << x.size();
  }
}

// The float logistic kernel gives the bits the LSTM's gates had from Eigen's packet logistic
// (GateMath<float>::sigmoid: whole SSE2 packets) on every ISA: random values over both of its
// branches (the rational approximation from -9 up, Eigen's packet exp below), the edges of the
// branches and of the exp's clamp, results that are subnormal, and the special values.
TEST(Kernels, LogisticIsEigensFloatLogisticBitForBitOnEveryIsa) {
  IsaGuard guard;
  std::mt19937_64 gen(22);
  std::vector<float> x;
  for (float scale : {1e-5f, 0.1f, 1.0f, 8.0f, 9.5f, 20.0f, 100.0f, 1000.0f}) {
    std::uniform_real_distribution<float> ud(-scale, scale);
    for (int i = 0; i < 20000; ++i) x.push_back(ud(gen));
  }
  const float cut = 15.6437711715698242f;
  for (float v : {0.0f, -0.0f, -9.0f, std::nextafter(-9.0f, 0.0f), std::nextafter(-9.0f, -10.0f),
                  cut, std::nextafter(cut, 0.0f), std::nextafter(cut, 20.0f), 88.723f, -88.723f,
                  std::nextafter(-88.723f, 0.0f), std::nextafter(-88.723f, -100.0f), -87.0f,
                  -87.4f, -88.0f, -100.0f, -278.0f, -1e30f, 1e-42f, -1e-42f,
                  std::numeric_limits<float>::max(), -std::numeric_limits<float>::max(),
                  std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
                  std::numeric_limits<float>::quiet_NaN()})
    x.push_back(v);
  x.push_back(-12.0f);  // an odd length
  std::vector<float> want = x;
  Vector<float> scratch;
  GateMath<float>::sigmoid(want.data(), static_cast<Index>(want.size()), scratch);
  for (Isa isa : supported_isas()) {
    kernel::set_isa(isa);
    std::vector<float> got = x;
    kernel::logistic(static_cast<Idx>(got.size()), got.data());
    std::size_t differ = 0;
    for (std::size_t i = 0; i < x.size(); ++i)
      differ += std::memcmp(&got[i], &want[i], sizeof(float)) != 0;
    EXPECT_EQ(differ, 0u) << kernel::isa_name(isa) << ": of " << x.size();
  }
}

// Eigen's heap blocks start on a 64-byte cache line (CMakeLists.txt: EIGEN_MAX_ALIGN_BYTES), so
// the kernels' AVX-512 loads of a network's columns never straddle two lines.
TEST(Kernels, EigenBlocksAndNetworkParametersStartOnACacheLine) {
  for (Index n : {1, 3, 17, 1000}) {
    Vector<float> v(n);
    Matrix<double> m(n, 3);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(v.data()) % 64, 0u) << n;
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(m.data()) % 64, 0u) << n;
  }
  erts::rng::Generator g(3);
  MLP<float> mlp(MLPConfig{.in = 5, .out = 3, .width = 64, .depth = 2}, g);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(mlp.params().data()) % 64, 0u);
}

// kernel::transpose writes out(j, i) = a(i, j) (out: cols x rows, leading dimension cols),
// through its 4 x 4 blocks and its element-by-element edges alike.
template <class T>
void check_transpose() {
  std::mt19937 gen(11);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  for (Idx rows : {1, 3, 4, 5, 8, 13, 16, 512})
    for (Idx cols : {1, 2, 4, 7, 12, 24, 128}) {
      const Idx lda = rows + 3;
      std::vector<T> a(static_cast<std::size_t>(lda * cols));
      for (T& v : a) v = static_cast<T>(u(gen));
      std::vector<T> out(static_cast<std::size_t>(rows * cols), T(7));
      kernel::transpose(rows, cols, a.data(), lda, out.data());
      for (Idx i = 0; i < rows; ++i)
        for (Idx j = 0; j < cols; ++j)
          ASSERT_EQ(out[static_cast<std::size_t>(j + i * cols)], a[static_cast<std::size_t>(i + j * lda)])
              << rows << " x " << cols << " at (" << i << ", " << j << ")";
    }
}
TEST(Kernels, TransposeIsTheMatrixTransposed) {
  check_transpose<float>();
  check_transpose<double>();
}

// ReLU's backward, d *= (a > 0 ? 1 : 0), is that product for every element on every ISA: whole
// vectors and the elements after them, NaNs, signed zeros, infinities and subnormals in either
// operand.
template <class T>
void check_relu_backward() {
  IsaGuard guard;
  const T inf = std::numeric_limits<T>::infinity(), nan = std::numeric_limits<T>::quiet_NaN();
  const T tiny = std::numeric_limits<T>::denorm_min();
  const std::vector<T> special = {T(0), -T(0), T(1.5), T(-2), inf, -inf, nan, -nan, tiny, -tiny};
  for (Idx n : {1, 3, 5, 15, 17, 37, 100}) {
    std::vector<T> d(static_cast<std::size_t>(n)), a(d.size());
    for (std::size_t i = 0; i < d.size(); ++i) {
      d[i] = special[(i * 3) % special.size()];
      a[i] = special[(i * 7 + 1) % special.size()];
    }
    std::vector<T> want(d.size());
    for (std::size_t i = 0; i < d.size(); ++i) {
      volatile T mask = a[i] > T(0) ? T(1) : T(0);
      volatile T prod = d[i] * mask;
      want[i] = prod;
    }
    for (Isa isa : supported_isas()) {
      kernel::set_isa(isa);
      std::vector<T> got = d;
      kernel::relu_backward(n, got.data(), a.data());
      EXPECT_EQ(std::memcmp(got.data(), want.data(), got.size() * sizeof(T)), 0)
          << kernel::isa_name(isa) << " n=" << n;
    }
  }
}
TEST(Kernels, ReluBackwardIsItsProductOnEveryIsa) {
  check_relu_backward<float>();
  check_relu_backward<double>();
}

TEST(Kernels, AdamAndGradientNormAreTheSameBitsOnEveryIsa) {
  IsaGuard guard;
  std::mt19937_64 gen(9);
  std::normal_distribution<float> nd(0.0f, 1.0f);
  const std::size_t n = 4482;  // the CartPole Q-network's size: not a multiple of 16
  std::vector<float> p0(n), g0(n);
  for (std::size_t i = 0; i < n; ++i) p0[i] = nd(gen), g0[i] = 3.0f * nd(gen);

  // the norm's documented order, by hand
  double lanes[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  for (std::size_t i = 0; i < n; ++i) {
    const double v = g0[i];
    lanes[i % 8] = lanes[i % 8] + v * v;
  }
  const double want_norm =
      std::sqrt(((lanes[0] + lanes[1]) + (lanes[2] + lanes[3])) + ((lanes[4] + lanes[5]) + (lanes[6] + lanes[7])));

  std::vector<float> first_p;
  for (Isa isa : supported_isas()) {
    kernel::set_isa(isa);
    std::vector<float> p = p0, g = g0;
    Adam<float> adam(static_cast<Index>(n), AdamConfig{.lr = 1e-3});
    double norm = 0;
    for (int step = 0; step < 5; ++step) {
      g = g0;
      norm = clip_grad_norm<float>(std::span<float>(g), 10.0);
      adam.step(std::span<float>(p), std::span<const float>(g));
    }
    EXPECT_EQ(norm, want_norm) << kernel::isa_name(isa);
    if (first_p.empty())
      first_p = p;
    else
      EXPECT_EQ(std::memcmp(p.data(), first_p.data(), n * sizeof(float)), 0) << kernel::isa_name(isa);
  }
}

}  // namespace

namespace {

// A whole ReLU MLP backward (the dW, db, dX products, the transpose, ReLU's mask): the same
// gradient bits on every ISA.
TEST(Kernels, MlpBackwardIsTheSameBitsOnEveryIsa) {
  IsaGuard guard;
  std::mt19937_64 gen(21);
  std::normal_distribution<float> nd(0.0f, 1.0f);
  Matrix<float> x(4, 64), dy(2, 64);
  for (Idx i = 0; i < x.size(); ++i) x.data()[i] = nd(gen);
  for (Idx i = 0; i < dy.size(); ++i) dy.data()[i] = nd(gen);
  std::vector<float> first;
  for (Isa isa : supported_isas()) {
    kernel::set_isa(isa);
    erts::rng::Generator init(2);
    MLP<float> net(MLPConfig{.in = 4, .out = 2, .width = 64, .depth = 2,
                             .activation = Activation::relu},
                   init);
    net.forward(x);
    net.zero_grad();
    Matrix<float> dx;
    net.backward(dy, &dx);
    std::vector<float> g(net.grads().begin(), net.grads().end());
    g.insert(g.end(), dx.data(), dx.data() + dx.size());
    if (first.empty())
      first = g;
    else
      EXPECT_EQ(std::memcmp(g.data(), first.data(), g.size() * sizeof(float)), 0)
          << kernel::isa_name(isa);
  }
}

}  // namespace
