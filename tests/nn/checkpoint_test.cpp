// Checkpoint round trip (bit-exact), and rejection of corrupt or mismatched files.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include "components/nn/adam.hpp"
#include "components/nn/checkpoint.hpp"
#include "components/nn/lstm.hpp"
#include "components/nn/mlp.hpp"

namespace erts::nn {
namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("erts_nn_" + name + "_" + std::to_string(::getpid()) + ".bin"))
      .string();
}

TEST(Checkpoint, RoundTripIsBitExact) {
  rng::Generator g(1);
  const MLPConfig cfg{.in = 4, .out = 2, .width = 8, .depth = 2};
  MLP<float> q(cfg, g);
  LSTM<double> lstm(LSTMConfig{.in = 3, .hidden = 5}, g);
  Adam<float> adam(q.param_count(), AdamConfig{});
  for (auto& x : q.grads()) x = static_cast<float>(g.standard_normal());
  adam.step(q.params(), q.grads());

  const std::string path = temp_path("roundtrip");
  CheckpointWriter w;
  w.add("q", q.params());
  w.add("lstm", lstm.params());
  w.add("adam.m", adam.m());
  w.add("adam.v", adam.v());
  w.add_int("adam.t", adam.step_count());
  w.write(path);

  MLP<float> q2(cfg);
  LSTM<double> lstm2(LSTMConfig{.in = 3, .hidden = 5});
  Adam<float> adam2(q.param_count(), AdamConfig{});
  CheckpointReader r(path);
  EXPECT_EQ(r.names(), (std::vector<std::string>{"adam.m", "adam.t", "adam.v", "lstm", "q"}));
  r.read("q", q2.params());
  r.read("lstm", lstm2.params());
  r.read("adam.m", adam2.m());
  r.read("adam.v", adam2.v());
  adam2.set_step_count(r.read_int("adam.t"));
  EXPECT_EQ(std::memcmp(q.params().data(), q2.params().data(), q.params().size_bytes()), 0);
  EXPECT_EQ(std::memcmp(lstm.params().data(), lstm2.params().data(), lstm.params().size_bytes()),
            0);
  EXPECT_EQ(adam2.step_count(), 1);
  // Resumed training continues exactly as uninterrupted training.
  adam.step(q.params(), q.grads());
  adam2.step(q2.params(), q.grads());
  EXPECT_EQ(std::memcmp(q.params().data(), q2.params().data(), q.params().size_bytes()), 0);

  std::vector<double> wrong_type(q.params().size());
  EXPECT_THROW(r.read("q", std::span(wrong_type)), CheckpointError);
  std::vector<float> wrong_size(3);
  EXPECT_THROW(r.read("q", std::span(wrong_size)), CheckpointError);
  EXPECT_THROW(r.read("missing", std::span(wrong_size)), CheckpointError);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  std::filesystem::remove(path);
}

TEST(Checkpoint, CorruptOrTruncatedFilesAreRejected) {
  const std::string path = temp_path("corrupt");
  std::vector<double> v{1.0, 2.0, 3.0};
  CheckpointWriter w;
  w.add("v", std::span<const double>(v));
  w.write(path);
  std::string bytes;
  {
    std::ifstream f(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(f), {});
  }
  auto write_bytes = [&](const std::string& b) {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.write(b.data(), static_cast<std::streamsize>(b.size()));
  };
  std::string flipped = bytes;
  flipped[30] ^= 1;
  write_bytes(flipped);
  EXPECT_THROW(CheckpointReader{path}, CheckpointError);
  write_bytes(bytes.substr(0, bytes.size() - 5));
  EXPECT_THROW(CheckpointReader{path}, CheckpointError);
  write_bytes("not a checkpoint at all");
  EXPECT_THROW(CheckpointReader{path}, CheckpointError);
  std::filesystem::remove(path);
  EXPECT_THROW(CheckpointReader{path}, CheckpointError);
  CheckpointWriter dup;
  dup.add("v", std::span<const double>(v));
  EXPECT_THROW(dup.add("v", std::span<const double>(v)), CheckpointError);
}

}  // namespace
}  // namespace erts::nn
