// components/nn/conv.hpp: the Nature-DQN encoder (conv 32 8x8/4, 64 4x4/2, 64 3x3/1, dense
// 512; ReLU) on 64 x 64 x 4 inputs (CarRacing downscaled to 64x64 grayscale, 4 stacked frames),
// batch 64, float: forward + backward (weight gradients, and the input gradients of every layer
// above the first, as an agent's update needs them) per sample, beside the same GEMMs alone
// (the same shapes through the same kernel on preallocated buffers). The target
// (docs/performance.md): the encoder within 2x of its own matrix products; the ratio of the
// two times in one run is it.
#include <benchmark/benchmark.h>

#include <vector>

#include "components/nn/conv.hpp"
#include "components/nn/kernels.hpp"

namespace {

using erts::nn::ConvConfig;
using erts::nn::ConvEncoder;
using erts::nn::Index;
using erts::nn::Matrix;
namespace kernel = erts::nn::kernel;

constexpr Index kBatch = 64;

ConvConfig nature64() {
  ConvConfig c;
  c.height = c.width = 64;
  c.channels = 4;
  return c;
}

Matrix<float> rand_mat(Index r, Index c, erts::rng::Generator& g) {
  Matrix<float> m(r, c);
  for (Index i = 0; i < m.size(); ++i) m.data()[i] = static_cast<float>(g.uniform(-1.0, 1.0));
  return m;
}

void BM_ConvEncoderForwardBackward(benchmark::State& state) {
  erts::rng::Generator g(1);
  ConvEncoder<float> enc(nature64(), g);
  const Matrix<float> x = rand_mat(enc.in(), kBatch, g), dy = rand_mat(enc.out(), kBatch, g);
  for (auto _ : state) {
    enc.zero_grad();
    benchmark::DoNotOptimize(enc.forward(x).data());
    enc.backward(dy);
    benchmark::DoNotOptimize(enc.grads().data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kBatch);
  state.counters["MAC/s"] = benchmark::Counter(3.0 * enc.macs_per_sample() * kBatch * static_cast<double>(state.iterations()),
                                               benchmark::Counter::kIsRate);
}

// The encoder's products alone: per affine map (3 convs over their patch matrices, the dense)
// the forward product, the weight gradient and the bias row sums, and the input gradient of
// every map but the first, with the shapes ConvEncoder uses.
void BM_ConvEncoderGemmsAlone(benchmark::State& state) {
  erts::rng::Generator g(2);
  const ConvEncoder<float> enc(nature64(), g);
  struct Map {
    Index out, k, n;  // W: out x k; X: k x n
    Matrix<float> w, wt, x, y, dy, dw, dx;
    std::vector<float> b, db;
  };
  std::vector<Map> maps;
  for (Index l = 0; l < enc.num_conv(); ++l) {
    const auto& s = enc.config().layers[static_cast<std::size_t>(l)];
    const Index cin = l == 0 ? enc.config().channels : enc.config().layers[static_cast<std::size_t>(l - 1)].out;
    maps.push_back({s.out, s.kernel * s.kernel * cin, enc.out_h(l) * enc.out_w(l) * kBatch, {}, {}, {}, {}, {}, {}, {}, {}, {}});
  }
  const Index last = enc.num_conv() - 1;
  maps.push_back({512, enc.out_h(last) * enc.out_w(last) * enc.config().layers.back().out, kBatch, {}, {}, {}, {}, {}, {}, {}, {}, {}});
  for (Map& m : maps) {
    m.w = rand_mat(m.out, m.k, g);
    m.wt = m.w.transpose();
    m.x = rand_mat(m.k, m.n, g);
    m.y.resize(m.out, m.n);
    m.dy = rand_mat(m.out, m.n, g);
    m.dw.setZero(m.out, m.k);
    m.dx.resize(m.k, m.n);
    m.b.assign(static_cast<std::size_t>(m.out), 0.0f);
    m.db.assign(static_cast<std::size_t>(m.out), 0.0f);
  }
  using kernel::GemmInit;
  for (auto _ : state) {
    for (Map& m : maps)
      kernel::gemm(m.out, m.n, m.k, m.w.data(), m.out, m.x.data(), 1, m.k, m.y.data(), m.out, GemmInit::bias, m.b.data());
    for (std::size_t i = maps.size(); i-- > 0;) {
      Map& m = maps[i];
      kernel::gemm(m.out, m.k, m.n, m.dy.data(), m.out, m.x.data(), m.k, 1, m.dw.data(), m.out, GemmInit::accumulate);
      kernel::gemm(m.out, 1, m.n, m.dy.data(), m.out, kernel::ones<float>(m.n), 1, m.n, m.db.data(), m.out,
                   GemmInit::accumulate);
      if (i > 0)
        kernel::gemm(m.k, m.n, m.out, m.wt.data(), m.k, m.dy.data(), 1, m.out, m.dx.data(), m.k, GemmInit::zero);
    }
    benchmark::DoNotOptimize(maps.back().y.data());
    benchmark::DoNotOptimize(maps.front().dw.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kBatch);
}

// One observation's forward (acting): the per-step cost of a rollout.
void BM_ConvEncoderForwardSingle(benchmark::State& state) {
  erts::rng::Generator g(3);
  ConvEncoder<float> enc(nature64(), g);
  const Matrix<float> x = rand_mat(enc.in(), 1, g);
  for (auto _ : state) benchmark::DoNotOptimize(enc.forward(x).data());
  state.SetItemsProcessed(state.iterations());
}

BENCHMARK(BM_ConvEncoderForwardBackward)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_ConvEncoderGemmsAlone)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_ConvEncoderForwardBackward)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_ConvEncoderGemmsAlone)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_ConvEncoderForwardSingle)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
