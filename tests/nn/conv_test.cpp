// The convolutional encoder (components/nn/conv.hpp): gradients against central finite
// differences (tanh, so no ReLU kink inside the difference) with and without the dense layer,
// im2col against a direct convolution, a sample's features the same bits alone as in a batch,
// the Nature network's shapes.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "components/nn/conv.hpp"
#include "tests/nn/gradcheck.hpp"

namespace erts::nn {
namespace {

using testing::expect_gradient;
using testing::random_matrix;
using testing::span_of;

ConvConfig small(Index features) {
  ConvConfig c;
  c.height = 9;
  c.width = 9;  // (9 - 3) / 2 + 1 = 4: every input position is read (an unread one has a zero gradient FD cannot check)
  c.channels = 2;
  c.layers = {{3, 3, 2}, {4, 2, 1}};
  c.features = features;
  c.activation = Activation::tanh;
  c.gain = 1.0;
  c.input_scale = 0.5;
  return c;
}

class ConvGrad : public ::testing::TestWithParam<int> {};  // features (0: none)

TEST_P(ConvGrad, GradientsMatchFiniteDifferences) {
  rng::Generator g(40 + GetParam());
  ConvEncoder<double> enc(small(GetParam()), g);
  for (auto& p : enc.params()) p += 0.05 * g.standard_normal();  // biases non-zero too
  EXPECT_EQ(enc.out_h(0), 4);
  EXPECT_EQ(enc.out_w(0), 4);
  EXPECT_EQ(enc.out_h(1), 3);
  EXPECT_EQ(enc.out_w(1), 3);
  EXPECT_EQ(enc.out(), GetParam() > 0 ? GetParam() : 3 * 3 * 4);
  Matrix<double> x = random_matrix(enc.in(), 3, g);
  const Matrix<double> r = random_matrix(enc.out(), 3, g);  // L = sum(r .* Y)
  auto loss = [&] { return enc.forward(x).cwiseProduct(r).sum(); };
  enc.zero_grad();
  enc.forward(x);
  Matrix<double> dx;
  enc.backward(r, &dx);
  std::vector<double> grads(enc.grads().begin(), enc.grads().end());
  expect_gradient(enc.params(), grads, loss, "ConvEncoder params");
  expect_gradient(span_of(x), span_of(dx), loss, "ConvEncoder input");
}

INSTANTIATE_TEST_SUITE_P(Features, ConvGrad, ::testing::Values(0, 5));

// Layer 0 against a direct sum over each kernel window (through tanh): the im2col
// product is the convolution.
TEST(Conv, FirstLayerIsTheDirectConvolution) {
  rng::Generator g(7);
  ConvConfig c = small(0);
  c.layers = {{3, 3, 2}};
  ConvEncoder<double> enc(c, g);
  for (auto& p : enc.params()) p = 0.2 * g.standard_normal();
  const Matrix<double> x = random_matrix(enc.in(), 2, g);
  const Matrix<double> y = enc.forward(x);
  const Index K = 3 * 3 * 2, cout = 3, oh = 4, ow = 4;
  const double* w = enc.params().data();
  const double* b = w + cout * K;
  for (Index s = 0; s < 2; ++s)
    for (Index oy = 0; oy < oh; ++oy)
      for (Index ox = 0; ox < ow; ++ox)
        for (Index co = 0; co < cout; ++co) {
          double z = b[co];
          for (Index ky = 0; ky < 3; ++ky)
            for (Index kx = 0; kx < 3; ++kx)
              for (Index ci = 0; ci < 2; ++ci) {
                const Index k = (ky * 3 + kx) * 2 + ci;
                z += w[co + cout * k] * 0.5 * x(((oy * 2 + ky) * 9 + ox * 2 + kx) * 2 + ci, s);
              }
          EXPECT_NEAR(y((oy * ow + ox) * cout + co, s), std::tanh(z), 1e-12) << oy << " " << ox << " " << co;
        }
}

TEST(Conv, ASampleIsTheSameBitsAloneAndInABatch) {
  rng::Generator g(8);
  ConvConfig c;  // Nature layers on 64 x 64 x 4
  c.height = c.width = 64;
  ConvEncoder<float> enc(c, g);
  EXPECT_EQ(enc.out_h(0), 15);
  EXPECT_EQ(enc.out_h(1), 6);
  EXPECT_EQ(enc.out_h(2), 4);
  EXPECT_EQ(enc.out(), 512);
  Matrix<float> x(enc.in(), 5);
  for (Index i = 0; i < x.size(); ++i) x.data()[i] = static_cast<float>(g.uniform(0.0, 1.0));
  const Matrix<float> all = enc.forward(x);
  for (Index s = 0; s < 5; ++s) {
    const Matrix<float> one = enc.forward(x.col(s));
    for (Index i = 0; i < enc.out(); ++i) ASSERT_EQ(one(i, 0), all(i, s)) << "sample " << s << " feature " << i;
  }
  EXPECT_NEAR(enc.macs_per_sample(), 32.0 * 256 * 225 + 64.0 * 512 * 36 + 64.0 * 576 * 16 + 512.0 * 1024, 0.5);
}

TEST(Conv, RejectsAKernelLargerThanItsInput) {
  ConvConfig c = small(0);
  c.layers = {{3, 3, 2}, {4, 5, 1}};
  EXPECT_THROW(ConvEncoder<double>{c}, std::invalid_argument);
}

}  // namespace
}  // namespace erts::nn
