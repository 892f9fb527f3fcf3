#include "components/nn/checkpoint.hpp"

#include <algorithm>
#include <bit>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>

#include "core/fault.hpp"

namespace erts::nn {

static_assert(std::endian::native == std::endian::little, "checkpoints are little-endian");

namespace {

constexpr char kMagic[8] = {'E', 'R', 'T', 'S', 'C', 'K', 'P', '1'};
enum : std::uint8_t { kF32 = 1, kF64 = 2, kI64 = 3 };

std::uint64_t fnv1a(const char* p, std::size_t n) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(p[i]);
    h *= 0x100000001b3ULL;
  }
  return h;
}

template <class U>
void put(std::string& s, U v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof v);
}

template <class U>
U get(const std::string& s, std::size_t& pos, const std::string& path) {
  if (pos + sizeof(U) > s.size()) throw CheckpointError(path + ": truncated checkpoint");
  U v;
  std::memcpy(&v, s.data() + pos, sizeof v);
  pos += sizeof v;
  return v;
}

const char* type_name(std::uint8_t t) {
  return t == kF32 ? "float32" : t == kF64 ? "float64" : t == kI64 ? "int64" : "unknown";
}

}  // namespace

void CheckpointWriter::add_raw(const std::string& name, std::uint8_t type, const void* data,
                               std::size_t n, std::size_t elem) {
  if (std::find(names_.begin(), names_.end(), name) != names_.end())
    throw CheckpointError("checkpoint: duplicate entry '" + name + "'");
  names_.push_back(name);
  put(body_, static_cast<std::uint32_t>(name.size()));
  body_ += name;
  put(body_, type);
  put(body_, static_cast<std::uint64_t>(n));
  body_.append(static_cast<const char*>(data), n * elem);
  ++count_;
}

void CheckpointWriter::add(const std::string& name, std::span<const float> d) {
  add_raw(name, kF32, d.data(), d.size(), sizeof(float));
}
void CheckpointWriter::add(const std::string& name, std::span<const double> d) {
  add_raw(name, kF64, d.data(), d.size(), sizeof(double));
}
void CheckpointWriter::add(const std::string& name, std::span<const std::int64_t> d) {
  add_raw(name, kI64, d.data(), d.size(), sizeof(std::int64_t));
}

void CheckpointWriter::write(const std::string& path) const {
  std::string all(kMagic, sizeof kMagic);
  put(all, count_);
  all += body_;
  put(all, fnv1a(all.data(), all.size()));
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    const std::size_t half = all.size() / 2;
    f.write(all.data(), static_cast<std::streamsize>(half));
    f.flush();
    fault_point("checkpoint-write");  // the fault soak: die with the .tmp half written
    f.write(all.data() + half, static_cast<std::streamsize>(all.size() - half));
    f.flush();
    if (!f) throw CheckpointError(tmp + ": cannot write checkpoint");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw CheckpointError(path + ": cannot rename " + tmp + " into place");
}

CheckpointReader::CheckpointReader(const std::string& path) : path_(path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw CheckpointError(path + ": cannot open checkpoint");
  data_.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  if (data_.size() < sizeof kMagic + 16 || std::memcmp(data_.data(), kMagic, sizeof kMagic) != 0)
    throw CheckpointError(path + ": not an erts checkpoint");
  const std::size_t body_end = data_.size() - 8;
  std::size_t pos = body_end;
  const auto stored = get<std::uint64_t>(data_, pos, path);
  if (stored != fnv1a(data_.data(), body_end))
    throw CheckpointError(path + ": checksum mismatch (corrupt checkpoint)");
  pos = sizeof kMagic;
  const auto count = get<std::uint64_t>(data_, pos, path);
  for (std::uint64_t e = 0; e < count; ++e) {
    const auto len = get<std::uint32_t>(data_, pos, path);
    if (pos + len > body_end) throw CheckpointError(path + ": truncated checkpoint");
    std::string name = data_.substr(pos, len);
    pos += len;
    const auto type = get<std::uint8_t>(data_, pos, path);
    const auto n = get<std::uint64_t>(data_, pos, path);
    const std::size_t elem = type == kF32 ? 4 : 8;
    if (type < kF32 || type > kI64 || n > (body_end - pos) / elem)
      throw CheckpointError(path + ": bad entry '" + name + "'");
    entries_[name] = Entry{type, pos, static_cast<std::size_t>(n)};
    pos += static_cast<std::size_t>(n) * elem;
  }
  if (pos != body_end) throw CheckpointError(path + ": trailing bytes in checkpoint");
}

std::vector<std::string> CheckpointReader::names() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : entries_) out.push_back(k);
  return out;
}

std::size_t CheckpointReader::size(const std::string& name) const {
  auto it = entries_.find(name);
  if (it == entries_.end()) throw CheckpointError(path_ + ": no entry '" + name + "'");
  return it->second.count;
}

void CheckpointReader::read_raw(const std::string& name, std::uint8_t type, void* out,
                                std::size_t n, std::size_t elem) const {
  auto it = entries_.find(name);
  if (it == entries_.end()) throw CheckpointError(path_ + ": no entry '" + name + "'");
  const Entry& e = it->second;
  if (e.type != type)
    throw CheckpointError(path_ + ": entry '" + name + "' is " + type_name(e.type) + ", not " +
                          type_name(type));
  if (e.count != n)
    throw CheckpointError(path_ + ": entry '" + name + "' has " + std::to_string(e.count) +
                          " elements, expected " + std::to_string(n));
  // An empty entry (an empty span's data() may be null: memcpy's pointers must not be, even
  // for zero bytes; UBSan's nonnull-attribute check in make test-sanitize).
  if (n > 0) std::memcpy(out, data_.data() + e.offset, n * elem);
}

void CheckpointReader::read(const std::string& name, std::span<float> out) const {
  read_raw(name, kF32, out.data(), out.size(), sizeof(float));
}
void CheckpointReader::read(const std::string& name, std::span<double> out) const {
  read_raw(name, kF64, out.data(), out.size(), sizeof(double));
}
void CheckpointReader::read(const std::string& name, std::span<std::int64_t> out) const {
  read_raw(name, kI64, out.data(), out.size(), sizeof(std::int64_t));
}

}  // namespace erts::nn
