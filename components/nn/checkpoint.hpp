// Checkpoints: named flat arrays (network parameters, Adam moments, counters) in one binary
// file. Format (little-endian): "ERTSCKP1", u64 entry count, per entry {u32 name length,
// name, u8 type (1 float32, 2 float64, 3 int64), u64 element count, raw elements}, then the
// FNV-1a 64 hash of every preceding byte. Written to PATH.tmp and renamed, so a kill during
// the write leaves the previous checkpoint intact. Values round-trip bit for bit.
//
//   erts::nn::CheckpointWriter w;
//   w.add("q", q.params()); w.add("target", target.params());
//   w.add("adam.m", adam.m()); w.add("adam.v", adam.v());
//   w.add_int("adam.t", adam.step_count());
//   w.write("out/trial/ckpt.bin");
//   erts::nn::CheckpointReader r("out/trial/ckpt.bin");   // throws on a corrupt file
//   r.read("q", q.params());   // throws if missing, or of another type or size
#pragma once
#include <cstdint>
#include <map>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace erts::nn {

struct CheckpointError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class CheckpointWriter {
 public:
  void add(const std::string& name, std::span<const float> data);
  void add(const std::string& name, std::span<const double> data);
  void add(const std::string& name, std::span<const std::int64_t> data);
  void add_int(const std::string& name, std::int64_t value) { add(name, std::span(&value, 1)); }
  void write(const std::string& path) const;  // throws CheckpointError on I/O failure

 private:
  void add_raw(const std::string& name, std::uint8_t type, const void* data, std::size_t n,
               std::size_t elem);
  std::string body_;
  std::uint64_t count_ = 0;
  std::vector<std::string> names_;
};

class CheckpointReader {
 public:
  explicit CheckpointReader(const std::string& path);
  bool has(const std::string& name) const { return entries_.count(name) != 0; }
  std::vector<std::string> names() const;
  std::size_t size(const std::string& name) const;
  void read(const std::string& name, std::span<float> out) const;
  void read(const std::string& name, std::span<double> out) const;
  void read(const std::string& name, std::span<std::int64_t> out) const;
  std::int64_t read_int(const std::string& name) const {
    std::int64_t v = 0;
    read(name, std::span(&v, 1));
    return v;
  }

 private:
  struct Entry {
    std::uint8_t type;
    std::size_t offset, count;
  };
  void read_raw(const std::string& name, std::uint8_t type, void* out, std::size_t n,
                std::size_t elem) const;
  std::string path_, data_;
  std::map<std::string, Entry> entries_;
};

}  // namespace erts::nn
