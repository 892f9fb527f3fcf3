#include "components/nn/checkpoint_state.hpp"

#include <utility>

namespace erts::nn {

void CheckpointState::add(Save save, Load load) {
  entries_.push_back({std::move(save), std::move(load), nullptr, nullptr});
}

void CheckpointState::add(const std::string& key, std::int64_t& v) {
  add([key, &v](CheckpointWriter& w) { w.add_int(key, v); },
      [key, &v](const CheckpointReader& r) { v = r.read_int(key); });
}

void CheckpointState::add(const std::string& key, int& v) {
  add([key, &v](CheckpointWriter& w) { w.add_int(key, v); },
      [key, &v](const CheckpointReader& r) { v = static_cast<int>(r.read_int(key)); });
}

void CheckpointState::add(const std::string& key, double& v) {
  add(key, std::span<double>(&v, 1));
}

void CheckpointState::add(const std::string& key, std::span<float> v) {
  add([key, v](CheckpointWriter& w) { w.add(key, std::span<const float>(v)); },
      [key, v](const CheckpointReader& r) { r.read(key, v); });
}

void CheckpointState::add(const std::string& key, std::span<double> v) {
  add([key, v](CheckpointWriter& w) { w.add(key, std::span<const double>(v)); },
      [key, v](const CheckpointReader& r) { r.read(key, v); });
}

void CheckpointState::add(const std::string& key, std::vector<float>& v) {
  add([key, &v](CheckpointWriter& w) { w.add(key, std::span<const float>(v)); },
      [key, &v](const CheckpointReader& r) {
        v.resize(r.size(key));
        r.read(key, std::span<float>(v));
      });
}

void CheckpointState::add(const std::string& key, std::vector<double>& v) {
  add([key, &v](CheckpointWriter& w) { w.add(key, std::span<const double>(v)); },
      [key, &v](const CheckpointReader& r) {
        v.resize(r.size(key));
        r.read(key, std::span<double>(v));
      });
}

namespace {
template <class T>
void add_as_int64(CheckpointState& s, const std::string& key, std::vector<T>& v) {
  s.add(
      [key, &v](CheckpointWriter& w) {
        const std::vector<std::int64_t> t(v.begin(), v.end());
        w.add(key, std::span<const std::int64_t>(t));
      },
      [key, &v](const CheckpointReader& r) {
        std::vector<std::int64_t> t(v.size());
        r.read(key, std::span<std::int64_t>(t));
        for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<T>(t[i]);
      });
}
}  // namespace

void CheckpointState::add(const std::string& key, std::vector<std::uint8_t>& v) {
  add_as_int64(*this, key, v);
}

void CheckpointState::add(const std::string& key, std::vector<int>& v) {
  add_as_int64(*this, key, v);
}

void CheckpointState::add(const std::string& key, Matrix<float>& m, Index rows) {
  add([key, &m](CheckpointWriter& w) {
        w.add(key, std::span<const float>(m.data(), static_cast<std::size_t>(m.size())));
      },
      [key, &m, rows](const CheckpointReader& r) {
        if (rows >= 0) {
          const auto n = static_cast<Index>(r.size(key));
          m.resize(rows, rows > 0 ? n / rows : 0);
        }
        r.read(key, std::span<float>(m.data(), static_cast<std::size_t>(m.size())));
      });
}

void CheckpointState::add(const std::string& key, rng::Generator& g) {
  add([key, &g](CheckpointWriter& w) { w.add(key, std::span<const std::int64_t>(g.save())); },
      [key, &g](const CheckpointReader& r) {
        std::vector<std::int64_t> words(r.size(key));
        r.read(key, std::span<std::int64_t>(words));
        g.load(words);
      });
}

CheckpointState& CheckpointState::when(std::function<bool()> cond) {
  entries_.push_back({nullptr, nullptr, std::move(cond), std::make_unique<CheckpointState>()});
  return *entries_.back().group;
}

void CheckpointState::save(CheckpointWriter& w) const {
  for (const Entry& e : entries_) {
    if (e.group) {
      if (e.cond()) e.group->save(w);
    } else {
      e.save(w);
    }
  }
}

void CheckpointState::load(const CheckpointReader& r) const {
  for (const Entry& e : entries_) {
    if (e.group) {
      if (e.cond()) e.group->load(r);
    } else {
      e.load(r);
    }
  }
}

}  // namespace erts::nn
