// LSTM: BPTT gradients against finite differences (full and truncated, with episode resets),
// and the per-step path against the sequence forward.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <string>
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

// The float cell kernels against the Eigen expressions LSTM<float> evaluated before them (the
// gates through GateMath's whole SSE2 packets, then the cell's array expressions, in the same
// order), bit for bit on every ISA: hidden 13 (no vector width divides it), 3 columns, one of
// them reset, pre-activations over the logistic's two branches.
TEST(LSTM, FloatCellKernelsAreTheEigenExpressionsTheyReplaced) {
  constexpr Index H = 13, B = 3;
  rng::Generator g(31);
  const Matrix<float> z0 = (random_matrix(4 * H, B, g, 6.0)).cast<float>();
  const Matrix<float> cp = random_matrix(H, B, g, 2.0).cast<float>();
  const Matrix<float> dh = random_matrix(H, B, g).cast<float>();
  const Matrix<float> dh_next = random_matrix(H, B, g).cast<float>();
  const Matrix<float> dc_next0 = random_matrix(H, B, g).cast<float>();
  const Vector<float> keep = (Vector<float>(B) << 1.0f, 0.0f, 1.0f).finished();

  // forward, as Eigen computed it
  Matrix<float> z = z0;
  Vector<float> scratch;
  for (Index j = 0; j < B; ++j) {
    float* col = z.col(j).data();
    GateMath<float>::sigmoid(col, 2 * H, scratch);
    GateMath<float>::tanh(col + 2 * H, H, scratch);
    GateMath<float>::sigmoid(col + 3 * H, H, scratch);
  }
  const Matrix<float> c = z.middleRows(H, H).cwiseProduct(cp) +
                          z.topRows(H).cwiseProduct(z.middleRows(2 * H, H));
  Matrix<float> tc = c;
  GateMath<float>::tanh(tc.data(), H * B, scratch);
  const Matrix<float> h = z.bottomRows(H).cwiseProduct(tc);
  // backward, as Eigen computed it
  const auto gi = z.topRows(H).array(), gf = z.middleRows(H, H).array();
  const auto gg = z.middleRows(2 * H, H).array(), go = z.bottomRows(H).array();
  const auto dht = dh.array() + dh_next.array();
  const Matrix<float> dc = (dc_next0.array() + dht * go * (1.0f - tc.array().square())).matrix();
  Matrix<float> dz(4 * H, B);
  dz.topRows(H).array() = dc.array() * gg * gi * (1.0f - gi);
  dz.middleRows(H, H).array() = dc.array() * cp.array() * gf * (1.0f - gf);
  dz.middleRows(2 * H, H).array() = dc.array() * gi * (1.0f - gg.square());
  dz.bottomRows(H).array() = dht * tc.array() * go * (1.0f - go);
  const Matrix<float> dc_next = ((dc.array() * gf).rowwise() * keep.transpose().array()).matrix();

  const kernel::Isa saved = kernel::active_isa();
  for (kernel::Isa isa : {kernel::Isa::sse2, kernel::Isa::avx2, kernel::Isa::avx512}) {
    if (!kernel::isa_supported(isa)) continue;
    kernel::set_isa(isa);
    SCOPED_TRACE(std::string(kernel::isa_name(isa)));
    Matrix<float> zk = z0, ck(H, B), tck(H, B), hk(H, B);
    kernel::lstm_forward_cell(H, B, zk.data(), cp.data(), ck.data(), tck.data(), hk.data());
    EXPECT_EQ(std::memcmp(zk.data(), z.data(), sizeof(float) * z.size()), 0);
    EXPECT_EQ(std::memcmp(ck.data(), c.data(), sizeof(float) * c.size()), 0);
    EXPECT_EQ(std::memcmp(tck.data(), tc.data(), sizeof(float) * tc.size()), 0);
    EXPECT_EQ(std::memcmp(hk.data(), h.data(), sizeof(float) * h.size()), 0);
    Matrix<float> dzk(4 * H, B), dck = dc_next0;
    kernel::lstm_backward_cell(H, B, z.data(), tc.data(), cp.data(), dh.data(), H,
                               dh_next.data(), dck.data(), keep.data(), dzk.data());
    EXPECT_EQ(std::memcmp(dzk.data(), dz.data(), sizeof(float) * dz.size()), 0);
    EXPECT_EQ(std::memcmp(dck.data(), dc_next.data(), sizeof(float) * dc_next.size()), 0);
  }
  kernel::set_isa(saved);
}

// A step of several samples at once (the rollout's envs) is step_single's bits column by column.
TEST(LSTM, StepBatchIsStepSinglePerColumn) {
  constexpr Index in = 5, H = 13, n = 6;
  rng::Generator g(32);
  LSTM<float> net(LSTMConfig{.in = in, .hidden = H, .forget_bias = 1.0}, g);
  const Matrix<float> x = random_matrix(in, n, g, 2.0).cast<float>();
  Matrix<float> h = random_matrix(H, n, g, 0.5).cast<float>();
  Matrix<float> c = random_matrix(H, n, g, 3.0).cast<float>();
  Matrix<float> h1 = h, c1 = c;
  for (int step = 0; step < 3; ++step) {
    net.step_batch(x.data(), n, h.data(), c.data());
    for (Index e = 0; e < n; ++e) {
      Vector<float> he = h1.col(e), ce = c1.col(e);
      net.step_single(std::span<const float>(x.col(e).data(), in), he, ce);
      h1.col(e) = he, c1.col(e) = ce;
    }
    EXPECT_EQ(std::memcmp(h.data(), h1.data(), sizeof(float) * h.size()), 0) << "step " << step;
    EXPECT_EQ(std::memcmp(c.data(), c1.data(), sizeof(float) * c.size()), 0) << "step " << step;
  }
}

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
