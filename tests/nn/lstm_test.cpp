// LSTM: BPTT gradients against finite differences (full and truncated, with episode resets),
// and the per-step path against the sequence forward.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "components/nn/kernels.hpp"
#include "components/nn/lstm.hpp"
#include "tests/nn/gradcheck.hpp"

namespace erts::nn {
namespace {

using testing::expect_gradient;
using testing::random_matrix;
using testing::span_of;

constexpr Index kIn = 3, kH = 4, kB = 2, kT = 5;

struct Fixture {
  rng::Generator g{21};
  LSTM<double> net;
  Matrix<double> x, h0, c0, r;  // loss = sum(r .* H)
  std::vector<std::uint8_t> resets;
  explicit Fixture(Index bptt)
      : net(LSTMConfig{.in = kIn, .hidden = kH, .bptt_length = bptt, .gain = 1.0}, g) {
    for (auto& v : net.b()) v = 0.3 * g.standard_normal();
    x = random_matrix(kIn, kT * kB, g);
    h0 = random_matrix(kH, kB, g, 0.5);
    c0 = random_matrix(kH, kB, g, 0.5);
    r = random_matrix(kH, kT * kB, g);
    resets.assign(kT * kB, 0);
    resets[3 * kB + 1] = 1;  // sample 1 starts a new episode at step 3
  }
};

TEST(LSTM, FullBpttGradientsMatchFiniteDifferences) {
  Fixture f(0);
  auto loss = [&] { return f.net.forward(f.x, kB, f.h0, f.c0, f.resets).cwiseProduct(f.r).sum(); };
  f.net.zero_grad();
  f.net.forward(f.x, kB, f.h0, f.c0, f.resets);
  Matrix<double> dx, dh0, dc0;
  f.net.backward(f.r, &dx, &dh0, &dc0);
  std::vector<double> grads(f.net.grads().begin(), f.net.grads().end());
  expect_gradient(f.net.params(), grads, loss, "LSTM params");
  expect_gradient(span_of(f.x), span_of(dx), loss, "LSTM input");
  expect_gradient(span_of(f.h0), span_of(dh0), loss, "LSTM h0");
  expect_gradient(span_of(f.c0), span_of(dc0), loss, "LSTM c0");
}

// Truncated BPTT with K = 2 over T = 5: chunks [0,2), [2,4), [4,5). The reference loss runs
// each chunk from the state the unperturbed network carries into it, so finite differences
// see exactly the dependence that truncation keeps.
TEST(LSTM, TruncatedBpttMatchesChunkwiseFiniteDifferences) {
  constexpr Index K = 2;
  Fixture f(K);
  // States carried into each chunk by the unperturbed network, inputs and initial state.
  std::vector<Matrix<double>> h_in, c_in;
  {
    LSTM<double> base = f.net;
    for (Index t0 = 0; t0 < kT; t0 += K) {
      if (t0 == 0) {
        h_in.push_back(f.h0);
        c_in.push_back(f.c0);
        continue;
      }
      LSTM<double> prefix = base;
      prefix.forward(f.x.leftCols(t0 * kB), kB, f.h0, f.c0,
                     std::span(f.resets).first(static_cast<std::size_t>(t0 * kB)));
      h_in.push_back(prefix.final_h());
      c_in.push_back(prefix.final_c());
    }
  }
  auto loss = [&] {
    double total = 0;
    for (Index t0 = 0, k = 0; t0 < kT; t0 += K, ++k) {
      const Index len = std::min(K, kT - t0);
      // Chunk 0 starts from the (possibly perturbed) h0, c0: they belong to chunk 0.
      const Matrix<double>& hs = k == 0 ? f.h0 : h_in[static_cast<std::size_t>(k)];
      const Matrix<double>& cs = k == 0 ? f.c0 : c_in[static_cast<std::size_t>(k)];
      const Matrix<double>& out =
          f.net.forward(f.x.middleCols(t0 * kB, len * kB), kB, hs, cs,
                        std::span(f.resets).subspan(static_cast<std::size_t>(t0 * kB),
                                                    static_cast<std::size_t>(len * kB)));
      total += out.cwiseProduct(f.r.middleCols(t0 * kB, len * kB)).sum();
    }
    return total;
  };
  f.net.zero_grad();
  f.net.forward(f.x, kB, f.h0, f.c0, f.resets);
  Matrix<double> dx, dh0, dc0;
  f.net.backward(f.r, &dx, &dh0, &dc0);
  std::vector<double> grads(f.net.grads().begin(), f.net.grads().end());
  expect_gradient(f.net.params(), grads, loss, "truncated LSTM params");
  expect_gradient(span_of(f.x), span_of(dx), loss, "truncated LSTM input");
  expect_gradient(span_of(f.h0), span_of(dh0), loss, "truncated LSTM h0");

  // Truncation must change the gradient (otherwise this test could not tell).
  Fixture full(0);
  full.net.zero_grad();
  full.net.forward(full.x, kB, full.h0, full.c0, full.resets);
  full.net.backward(full.r);
  double diff = 0;
  for (std::size_t i = 0; i < grads.size(); ++i)
    diff = std::max(diff, std::abs(grads[i] - full.net.grads()[i]));
  EXPECT_GT(diff, 1e-3);
}

TEST(LSTM, BpttLengthAtLeastSequenceIsFullBptt) {
  Fixture a(0), b(kT);
  for (Fixture* f : {&a, &b}) {
    f->net.zero_grad();
    f->net.forward(f->x, kB, f->h0, f->c0, f->resets);
    f->net.backward(f->r);
  }
  for (std::size_t i = 0; i < a.net.grads().size(); ++i)
    EXPECT_EQ(a.net.grads()[i], b.net.grads()[i]);
}

TEST(LSTM, StepSingleEqualsSequenceForward) {
  rng::Generator g(5);
  LSTM<float> net(LSTMConfig{.in = 4, .hidden = 16}, g);
  for (auto& v : net.b()) v = 0.3f * static_cast<float>(g.standard_normal());
  const Matrix<float> x = random_matrix(4, 6, g).cast<float>();
  const Matrix<float> zero = Matrix<float>::Zero(16, 1);
  const Matrix<float> hs = net.forward(x, 1, zero, zero);
  Vector<float> h = Vector<float>::Zero(16), c = h;
  for (Index t = 0; t < 6; ++t) {
    std::vector<float> obs(x.col(t).data(), x.col(t).data() + 4);
    net.step_single(std::span<const float>(obs), h, c);
    for (Index i = 0; i < 16; ++i) EXPECT_EQ(h[i], hs(i, t));  // bit for bit
  }
  for (Index i = 0; i < 16; ++i) EXPECT_EQ(c[i], net.final_c()(i, 0));
}

TEST(LSTM, ResetZeroesCarriedState) {
  rng::Generator g(6);
  LSTM<double> net(LSTMConfig{.in = 2, .hidden = 3}, g);
  const Matrix<double> x = random_matrix(2, 2, g);
  const Matrix<double> h0 = random_matrix(3, 1, g), c0 = random_matrix(3, 1, g);
  const std::vector<std::uint8_t> resets{0, 1};
  const Matrix<double> with_reset = net.forward(x, 1, h0, c0, resets);
  const Matrix<double> zero = Matrix<double>::Zero(3, 1);
  const Matrix<double> fresh = net.forward(x.rightCols(1), 1, zero, zero);
  EXPECT_TRUE(with_reset.col(1).isApprox(fresh.col(0), 1e-15));
}

// Every product on nn/kernels.hpp and the gates on whole packets: forward (all h_t, final c),
// backward (every gradient, dX, dh0, dc0) and step_single are the same bits on every ISA this
// CPU supports, in float and double, with odd sizes (hidden 13: rows not a multiple of any
// vector width), a batch of 3, truncation and resets; and step_single is forward's column.
template <class T>
struct IsaRun {
  std::vector<T> hs, c, grads, dx, dh0, dc0, single_h, single_c;
};

template <class T>
IsaRun<T> run_lstm(Index in, Index hidden, Index batch, Index steps, Index bptt) {
  rng::Generator g(77);
  LSTM<T> net(LSTMConfig{.in = in, .hidden = hidden, .bptt_length = bptt, .forget_bias = 1.0}, g);
  for (auto& v : net.b()) v = static_cast<T>(0.3 * g.standard_normal());
  const Matrix<T> x = random_matrix(in, steps * batch, g, 2.0).cast<T>();
  const Matrix<T> h0 = random_matrix(hidden, batch, g, 0.5).cast<T>();
  const Matrix<T> c0 = random_matrix(hidden, batch, g, 3.0).cast<T>();
  const Matrix<T> dh = random_matrix(hidden, steps * batch, g).cast<T>();
  std::vector<std::uint8_t> resets(static_cast<std::size_t>(steps * batch), 0);
  resets[static_cast<std::size_t>(2 * batch + 1)] = 1;
  IsaRun<T> r;
  net.zero_grad();
  const Matrix<T> hs = net.forward(x, batch, h0, c0, resets);
  r.hs.assign(hs.data(), hs.data() + hs.size());
  r.c.assign(net.final_c().data(), net.final_c().data() + net.final_c().size());
  Matrix<T> dx, dh0, dc0;
  net.backward(dh, &dx, &dh0, &dc0);
  r.grads.assign(net.grads().begin(), net.grads().end());
  r.dx.assign(dx.data(), dx.data() + dx.size());
  r.dh0.assign(dh0.data(), dh0.data() + dh0.size());
  r.dc0.assign(dc0.data(), dc0.data() + dc0.size());
  // step_single through sample 0's sequence (no reset in it) equals forward's columns.
  Vector<T> h = h0.col(0), c = c0.col(0);
  for (Index t = 0; t < steps; ++t) {
    std::vector<T> obs(x.col(t * batch).data(), x.col(t * batch).data() + in);
    net.step_single(std::span<const T>(obs), h, c);
    for (Index i = 0; i < hidden; ++i) EXPECT_EQ(h[i], hs(i, t * batch)) << "t " << t << " i " << i;
    r.single_h.insert(r.single_h.end(), h.data(), h.data() + hidden);
  }
  r.single_c.assign(c.data(), c.data() + hidden);
  return r;
}

template <class T>
void expect_same_on_every_isa() {
  const kernel::Isa saved = kernel::active_isa();
  std::vector<IsaRun<T>> runs;
  std::vector<kernel::Isa> isas;
  for (kernel::Isa isa : {kernel::Isa::sse2, kernel::Isa::avx2, kernel::Isa::avx512}) {
    if (!kernel::isa_supported(isa)) continue;
    kernel::set_isa(isa);
    isas.push_back(isa);
    runs.push_back(run_lstm<T>(5, 13, 3, 7, 3));
  }
  kernel::set_isa(saved);
  ASSERT_FALSE(runs.empty());
  std::printf("LSTM compared on %zu ISAs\n", runs.size());
  for (std::size_t k = 1; k < runs.size(); ++k) {
    SCOPED_TRACE(std::string(kernel::isa_name(isas[k])) + " vs sse2");
    EXPECT_EQ(runs[k].hs, runs[0].hs);
    EXPECT_EQ(runs[k].c, runs[0].c);
    EXPECT_EQ(runs[k].grads, runs[0].grads);
    EXPECT_EQ(runs[k].dx, runs[0].dx);
    EXPECT_EQ(runs[k].dh0, runs[0].dh0);
    EXPECT_EQ(runs[k].dc0, runs[0].dc0);
    EXPECT_EQ(runs[k].single_h, runs[0].single_h);
    EXPECT_EQ(runs[k].single_c, runs[0].single_c);
  }
}

TEST(LSTM, FloatSameBitsOnEveryIsaAndStepSingleIsForwardsColumn) { expect_same_on_every_isa<float>(); }
TEST(LSTM, DoubleSameBitsOnEveryIsaAndStepSingleIsForwardsColumn) { expect_same_on_every_isa<double>(); }

// The double tanh built from the packet exp (lstm.hpp GateMath) against std::tanh, and the
// gates' values do not depend on where in memory or in a run they sit.
TEST(LSTM, GateMathAccurateAndPositionIndependent) {
  std::vector<double> xs;
  for (int i = -4000; i <= 4000; ++i) xs.push_back(i * 0.005 + 1e-4);
  xs.push_back(0.0);
  xs.push_back(0.125);
  xs.push_back(-0.125);
  xs.push_back(1e-300);
  xs.push_back(40.0);
  xs.push_back(-800.0);
  std::vector<double> t = xs;
  Vector<double> scratch;
  GateMath<double>::tanh(t.data(), static_cast<Index>(t.size()), scratch);
  for (std::size_t i = 0; i < xs.size(); ++i)
    EXPECT_NEAR(t[i], std::tanh(xs[i]), 4e-16 * std::max(1.0, std::abs(std::tanh(xs[i])) * 4) +
                                            std::abs(std::tanh(xs[i])) * 1e-15)
        << xs[i];
  for (std::size_t off = 1; off < 5; ++off) {  // the same values at other offsets and lengths
    std::vector<float> a(xs.begin(), xs.end()), b(a.begin() + off, a.end());
    std::vector<float> sa = a, sb = b;
    Vector<float> sf;
    GateMath<float>::sigmoid(sa.data(), static_cast<Index>(sa.size()), sf);
    GateMath<float>::sigmoid(sb.data(), static_cast<Index>(sb.size()), sf);
    for (std::size_t i = 0; i < sb.size(); ++i) ASSERT_EQ(sb[i], sa[i + off]);
    sa = a, sb = b;
    GateMath<float>::tanh(sa.data(), static_cast<Index>(sa.size()), sf);
    GateMath<float>::tanh(sb.data(), static_cast<Index>(sb.size()), sf);
    for (std::size_t i = 0; i < sb.size(); ++i) ASSERT_EQ(sb[i], sa[i + off]);
  }
}

}  // namespace
}  // namespace erts::nn
