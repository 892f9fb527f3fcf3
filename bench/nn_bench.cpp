// components/nn: forward+backward time per sample for the MLP 64x64 (batch 64, CartPole
// input 4, output 2) and an LSTM 128 (input 4, batch 16 x 32 steps), each beside the same-
// shaped GEMMs alone (the target, docs/performance.md: MLP within 1.5x of its GEMMs), in float
// and double; plus the per-step single-observation forward. The MLP runs on erts's kernels
// (nn/kernels.hpp) at each instruction set this CPU has (argument 0 sse2, 1 avx2, 2 avx512f:
// the same bits, different speed), beside the same products through the kernel and through
// Eigen's GEMM.
#include <benchmark/benchmark.h>

#include <string>

#include <Eigen/Core>

#include "components/nn/categorical.hpp"
#include "components/nn/kernels.hpp"
#include "components/nn/lstm.hpp"
#include "components/nn/mlp.hpp"

namespace {

using erts::nn::Activation;
using erts::nn::Index;
using erts::nn::LSTM;
using erts::nn::LSTMConfig;
using erts::nn::Matrix;
using erts::nn::MLP;
using erts::nn::MLPConfig;

constexpr Index kIn = 4, kWidth = 64, kOut = 2, kBatch = 64;

template <class T>
Matrix<T> rand_mat(Index r, Index c) {
  erts::rng::Generator g(99);
  Matrix<T> m(r, c);
  for (Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<T>(g.uniform(-1, 1));
  return m;
}

namespace kernel = erts::nn::kernel;

// Runs the benchmark at ISA state.range(0) (skipped where the CPU lacks it); restores after.
struct UseIsa {
  kernel::Isa saved = kernel::active_isa();
  bool ok;
  explicit UseIsa(benchmark::State& state) {
    const auto isa = static_cast<kernel::Isa>(state.range(0));
    ok = kernel::isa_supported(isa);
    if (ok) {
      kernel::set_isa(isa);
      state.SetLabel(std::string(kernel::isa_name(isa)));
    } else {
      state.SkipWithError("ISA not supported by this CPU");
    }
  }
  ~UseIsa() { kernel::set_isa(saved); }
};

template <class T, Activation A>
void BM_MlpForwardBackward(benchmark::State& state) {
  UseIsa use(state);
  if (!use.ok) return;
  erts::rng::Generator g(1);
  MLP<T> net(MLPConfig{.in = kIn, .out = kOut, .width = kWidth, .depth = 2, .activation = A}, g);
  const Matrix<T> x = rand_mat<T>(kIn, kBatch), dy = rand_mat<T>(kOut, kBatch);
  for (auto _ : state) {
    net.zero_grad();
    benchmark::DoNotOptimize(net.forward(x).data());
    net.backward(dy);
    benchmark::DoNotOptimize(net.grads().data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kBatch);
}

// The eight products of one forward+backward through erts's kernel: three forward products,
// three weight gradients, two input gradients (none into the observation), as MLP does them.
template <class T>
void BM_MlpKernelGemmsAlone(benchmark::State& state) {
  UseIsa use(state);
  if (!use.ok) return;
  const Matrix<T> w0 = rand_mat<T>(kWidth, kIn), w1 = rand_mat<T>(kWidth, kWidth),
                  w2 = rand_mat<T>(kOut, kWidth), x = rand_mat<T>(kIn, kBatch),
                  dy = rand_mat<T>(kOut, kBatch), w1t = w1.transpose(), w2t = w2.transpose();
  Matrix<T> a1(kWidth, kBatch), a2(kWidth, kBatch), y(kOut, kBatch), d2(kWidth, kBatch),
      d1(kWidth, kBatch), g0(kWidth, kIn), g1(kWidth, kWidth), g2(kOut, kWidth);
  const erts::nn::Vector<T> b = erts::nn::Vector<T>::Zero(kWidth);
  using kernel::GemmInit;
  for (auto _ : state) {
    kernel::gemm(kWidth, kBatch, kIn, w0.data(), kWidth, x.data(), 1, kIn, a1.data(), kWidth, GemmInit::bias, b.data());
    kernel::gemm(kWidth, kBatch, kWidth, w1.data(), kWidth, a1.data(), 1, kWidth, a2.data(), kWidth, GemmInit::bias, b.data());
    kernel::gemm(kOut, kBatch, kWidth, w2.data(), kOut, a2.data(), 1, kWidth, y.data(), kOut, GemmInit::bias, b.data());
    kernel::gemm(kOut, kWidth, kBatch, dy.data(), kOut, a2.data(), kWidth, 1, g2.data(), kOut, GemmInit::accumulate);
    kernel::gemm(kWidth, kBatch, kOut, w2t.data(), kWidth, dy.data(), 1, kOut, d2.data(), kWidth, GemmInit::zero);
    kernel::gemm(kWidth, kWidth, kBatch, d2.data(), kWidth, a1.data(), kWidth, 1, g1.data(), kWidth, GemmInit::accumulate);
    kernel::gemm(kWidth, kBatch, kWidth, w1t.data(), kWidth, d2.data(), 1, kWidth, d1.data(), kWidth, GemmInit::zero);
    kernel::gemm(kWidth, kIn, kBatch, d1.data(), kWidth, x.data(), kIn, 1, g0.data(), kWidth, GemmInit::accumulate);
    benchmark::DoNotOptimize(y.data());
    benchmark::DoNotOptimize(g0.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kBatch);
}

// The same eight products through Eigen's GEMM (SSE2 in the default build).
template <class T>
void BM_MlpEigenGemmsAlone(benchmark::State& state) {
  const Matrix<T> w0 = rand_mat<T>(kWidth, kIn), w1 = rand_mat<T>(kWidth, kWidth),
                  w2 = rand_mat<T>(kOut, kWidth), x = rand_mat<T>(kIn, kBatch),
                  dy = rand_mat<T>(kOut, kBatch);
  Matrix<T> a1(kWidth, kBatch), a2(kWidth, kBatch), y(kOut, kBatch), d2(kWidth, kBatch),
      d1(kWidth, kBatch), g0(kWidth, kIn), g1(kWidth, kWidth), g2(kOut, kWidth);
  for (auto _ : state) {
    a1.noalias() = w0 * x;
    a2.noalias() = w1 * a1;
    y.noalias() = w2 * a2;
    g2.noalias() = dy * a2.transpose();
    d2.noalias() = w2.transpose() * dy;
    g1.noalias() = d2 * a1.transpose();
    d1.noalias() = w1.transpose() * d2;
    g0.noalias() = d1 * x.transpose();
    benchmark::DoNotOptimize(y.data());
    benchmark::DoNotOptimize(g0.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kBatch);
}

template <class T>
void BM_MlpForwardSingle(benchmark::State& state) {
  erts::rng::Generator g(1);
  MLP<T> net(MLPConfig{.in = kIn, .out = kOut, .width = kWidth, .depth = 2,
                       .activation = Activation::relu},
             g);
  const std::vector<float> obs{0.01f, -0.2f, 0.03f, 0.4f};
  for (auto _ : state) {
    const auto& q = net.forward_single(std::span<const float>(obs));
    benchmark::DoNotOptimize(erts::nn::Categorical<T>::argmax(q));
  }
  state.SetItemsProcessed(state.iterations());
}

constexpr Index kHidden = 128, kLB = 16, kLT = 32;

template <class T>
void BM_LstmForwardBackward(benchmark::State& state) {
  erts::rng::Generator g(1);
  LSTM<T> net(LSTMConfig{.in = kIn, .hidden = kHidden, .bptt_length = 16}, g);
  const Matrix<T> x = rand_mat<T>(kIn, kLB * kLT), dh = rand_mat<T>(kHidden, kLB * kLT);
  const Matrix<T> h0 = Matrix<T>::Zero(kHidden, kLB);
  for (auto _ : state) {
    net.zero_grad();
    benchmark::DoNotOptimize(net.forward(x, kLB, h0, h0).data());
    net.backward(dh);
    benchmark::DoNotOptimize(net.grads().data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kLB * kLT);  // items: sample-steps
}

template <class T>
void BM_LstmGemmsAlone(benchmark::State& state) {
  const Index G = 4 * kHidden, N = kLB * kLT;
  const Matrix<T> wx = rand_mat<T>(G, kIn), wh = rand_mat<T>(G, kHidden), x = rand_mat<T>(kIn, N),
                  hp = rand_mat<T>(kHidden, N);
  Matrix<T> z(G, N), dz = rand_mat<T>(G, N), gx(G, kIn), gh(G, kHidden), dhp(kHidden, kLB);
  for (auto _ : state) {
    z.noalias() = wx * x;
    for (Index t = 0; t < kLT; ++t) z.middleCols(t * kLB, kLB).noalias() += wh * hp.middleCols(t * kLB, kLB);
    for (Index t = kLT - 1; t >= 0; --t) dhp.noalias() = wh.transpose() * dz.middleCols(t * kLB, kLB);
    gx.noalias() = dz * x.transpose();
    gh.noalias() = dz * hp.transpose();
    benchmark::DoNotOptimize(z.data());
    benchmark::DoNotOptimize(gh.data());
    benchmark::DoNotOptimize(dhp.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * N);
}

template <class T>
void BM_LstmStepSingle(benchmark::State& state) {
  erts::rng::Generator g(1);
  LSTM<T> net(LSTMConfig{.in = kIn, .hidden = kHidden}, g);
  erts::nn::Vector<T> h = erts::nn::Vector<T>::Zero(kHidden), c = h;
  const std::vector<float> obs{0.01f, -0.2f, 0.03f, 0.4f};
  for (auto _ : state) {
    net.step_single(std::span<const float>(obs), h, c);
    benchmark::DoNotOptimize(h.data());
  }
  state.SetItemsProcessed(state.iterations());
}

// MAC rates (multiply-accumulates per second) of the MLP 64x64 and an LSTM-128 in the same run,
// per ISA (argument as above). MLP, per sample: forward 4*64 + 64*64 + 64*2, weight gradients
// the same, input gradients 64*2 + 64*64 (none into the observation), bias gradients 64 + 64 + 2.
constexpr double kMlpMacsPerSample = 3 * (kIn * kWidth + kWidth * kWidth + kWidth * kOut) -
                                     kIn * kWidth + 2 * kWidth + kOut;

template <class T>
void BM_MlpMacRate(benchmark::State& state) {
  UseIsa use(state);
  if (!use.ok) return;
  erts::rng::Generator g(1);
  MLP<T> net(MLPConfig{.in = kIn, .out = kOut, .width = kWidth, .depth = 2,
                       .activation = Activation::relu}, g);
  const Matrix<T> x = rand_mat<T>(kIn, kBatch), dy = rand_mat<T>(kOut, kBatch);
  for (auto _ : state) {
    net.zero_grad();
    benchmark::DoNotOptimize(net.forward(x).data());
    net.backward(dy);
    benchmark::DoNotOptimize(net.grads().data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kBatch);
  state.counters["MAC/s"] = benchmark::Counter(
      kMlpMacsPerSample * kBatch * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate);
}

// LSTM-128 with BipedalWalker's input (24), 16 sequences x 128 steps, full BPTT, forward and
// backward with dL/dX. MACs per sample-step: W_x x and W_h h forward (4H (in + H)), dW_x, dW_h
// (4H (in + H)), db (4H), dX (4H in), and W_h^T dz on every step but the first (4H H).
constexpr Index kLIn = 24, kLB2 = 16, kLT2 = 128;
constexpr double kLstmMacs =
    double(kLB2) * (kLT2 * (2.0 * 4 * kHidden * (kLIn + kHidden) + 4 * kHidden + 4.0 * kHidden * kLIn) +
                    (kLT2 - 1) * 4.0 * kHidden * kHidden);

template <class T>
void BM_Lstm128MacRate(benchmark::State& state) {
  UseIsa use(state);
  if (!use.ok) return;
  erts::rng::Generator g(1);
  LSTM<T> net(LSTMConfig{.in = kLIn, .hidden = kHidden, .bptt_length = 0}, g);
  const Matrix<T> x = rand_mat<T>(kLIn, kLB2 * kLT2), dh = rand_mat<T>(kHidden, kLB2 * kLT2);
  const Matrix<T> h0 = Matrix<T>::Zero(kHidden, kLB2);
  Matrix<T> dx;
  for (auto _ : state) {
    net.zero_grad();
    benchmark::DoNotOptimize(net.forward(x, kLB2, h0, h0).data());
    net.backward(dh, &dx);
    benchmark::DoNotOptimize(net.grads().data());
    benchmark::DoNotOptimize(dx.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kLB2 * kLT2);  // items: sample-steps
  state.counters["MAC/s"] =
      benchmark::Counter(kLstmMacs * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// The products of walker_headline's LSTM-128 update, one at a time (float, the widest ISA):
// the recurrence W_h h over a minibatch's 2 sequences (512 x 128 by 128 x 2) and its backward
// W_h^T dz (128 x 512 by 512 x 2), once a step, against the wide ones: dW_h over a 64-column
// chunk (512 x 64 by 64 x 128), the input projection (512 x 24 by 24 x 512) and a rollout step
// of 8 envs (512 x 128 by 128 x 8). Argument: the shape's index in kShapes.
struct GemmShape {
  const char* name;
  Index m, n, k, b_rs, b_cs;
};
constexpr GemmShape kShapes[] = {{"recurrence 512x2x128", 512, 2, 128, 1, 128},
                                 {"recurrence backward 128x2x512", 128, 2, 512, 1, 512},
                                 {"dW_h 512x128x64", 512, 128, 64, 128, 1},
                                 {"input projection 512x512x24", 512, 512, 24, 1, 24},
                                 {"rollout 512x8x128", 512, 8, 128, 1, 128}};

// The recurrence's product (512 x 128 by 128 x 2) with W_h starting 0, 16 or 32 bytes past a
// 64-byte cache line (argument: the offset in floats): at an offset, every AVX-512 load of a
// column straddles two lines. Eigen's blocks start on a line (CMakeLists.txt), the networks'
// weight columns too.
void BM_RecurrenceAlignment(benchmark::State& state) {
  const Index off = state.range(0), m = 512, k = 128;
  erts::nn::Vector<float> buf = erts::nn::Vector<float>::Random(m * k + 16);
  const Matrix<float> b = rand_mat<float>(k, 2);
  Matrix<float> c = Matrix<float>::Zero(m, 2);
  for (auto _ : state) {
    erts::nn::kernel::gemm(m, 2, k, buf.data() + off, m, b.data(), 1, k, c.data(), m,
                           erts::nn::kernel::GemmInit::accumulate);
    benchmark::DoNotOptimize(c.data());
  }
  state.SetLabel(std::to_string(off * 4) + " bytes past a cache line");
  state.counters["MAC/s"] = benchmark::Counter(double(m) * 2 * k * static_cast<double>(state.iterations()),
                                               benchmark::Counter::kIsRate);
}

void BM_LstmProductShapes(benchmark::State& state) {
  const GemmShape& g = kShapes[state.range(0)];
  const Matrix<float> a = rand_mat<float>(g.m, g.k), b = rand_mat<float>(512, 512);
  Matrix<float> c = Matrix<float>::Zero(g.m, std::max<Index>(g.n, 1));
  for (auto _ : state) {
    erts::nn::kernel::gemm(g.m, g.n, g.k, a.data(), g.m, b.data(), g.b_rs, g.b_cs, c.data(), g.m,
                           erts::nn::kernel::GemmInit::accumulate);
    benchmark::DoNotOptimize(c.data());
  }
  state.SetLabel(g.name);
  state.counters["MAC/s"] = benchmark::Counter(
      double(g.m) * g.n * g.k * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

BENCHMARK(BM_LstmProductShapes)->DenseRange(0, 4);
BENCHMARK(BM_RecurrenceAlignment)->Arg(0)->Arg(4)->Arg(8);
BENCHMARK(BM_MlpMacRate<float>)->DenseRange(0, 2);
BENCHMARK(BM_Lstm128MacRate<float>)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MlpMacRate<double>)->DenseRange(0, 2);
BENCHMARK(BM_Lstm128MacRate<double>)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MlpForwardBackward<float, Activation::relu>)->DenseRange(0, 2);
BENCHMARK(BM_MlpForwardBackward<float, Activation::tanh>)->DenseRange(0, 2);
BENCHMARK(BM_MlpKernelGemmsAlone<float>)->DenseRange(0, 2);
BENCHMARK(BM_MlpEigenGemmsAlone<float>);
BENCHMARK(BM_MlpForwardBackward<double, Activation::relu>)->DenseRange(0, 2);
BENCHMARK(BM_MlpForwardBackward<double, Activation::tanh>)->DenseRange(0, 2);
BENCHMARK(BM_MlpKernelGemmsAlone<double>)->DenseRange(0, 2);
BENCHMARK(BM_MlpEigenGemmsAlone<double>);
BENCHMARK(BM_MlpForwardSingle<float>);
BENCHMARK(BM_MlpForwardSingle<double>);
BENCHMARK(BM_LstmForwardBackward<float>);
BENCHMARK(BM_LstmGemmsAlone<float>);
BENCHMARK(BM_LstmForwardBackward<double>);
BENCHMARK(BM_LstmGemmsAlone<double>);
BENCHMARK(BM_LstmStepSingle<float>);
BENCHMARK(BM_LstmStepSingle<double>);

}  // namespace

int main(int argc, char** argv) {
  // As build/erts: fixed GEMM blocking (docs/architecture.md, Determinism rules), so figures match training.
  Eigen::setCpuCacheSizes(32 * 1024, 512 * 1024, 8 * 1024 * 1024);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
