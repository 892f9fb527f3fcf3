// erts._erts: the Python binding of the C++ core (docs/python.md). It only binds: envs are built
// by the registry from the same parameter schemas as `erts env ID --set k=v` and manifests, a
// step is Env::step, a study is study::load_results and its metric values are trial_metrics,
// as `erts report` computes tables/trials.csv. The pure-Python layer (python/erts/*.py) adds the
// Gymnasium-shaped classes on top.
//
// Exceptions: erts::BadInput (a wrong id, parameter or input) becomes ValueError; an action of
// the wrong type TypeError, of the wrong shape, range or value ValueError; using an env in the
// wrong state (closed, never reset, its episode over) RuntimeError.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/params.hpp"
#include "core/results.hpp"
#include "envs/box2d/car_racing_env.hpp"
#include "envs/box2d/car_racing_render.hpp"
#include "envs/env.hpp"
#include "envs/image_wrappers.hpp"
#include "envs/registry.hpp"
#include "envs/rng/generator.hpp"
#include "reports/report.hpp"
#include "reports/spec.hpp"
#include "reports/table.hpp"
#include "study/store.hpp"

namespace py = pybind11;

namespace erts::python {
namespace {

using envs::Env;
using envs::Space;

// ---- Parameters ------------------------------------------------------------------------------

// A keyword argument's value as the text a manifest or `--set` would give: the C++ schema then
// checks its type and range (a float given for an Int parameter is refused there).
std::string param_text(const std::string& key, py::handle v) {
  py::handle numpy_generic = py::module_::import("numpy").attr("generic");
  py::object value = py::reinterpret_borrow<py::object>(v);
  if (py::isinstance(value, numpy_generic)) value = value.attr("item")();  // np.int64(3) -> 3
  if (PyBool_Check(value.ptr())) return value.ptr() == Py_True ? "true" : "false";
  if (PyLong_Check(value.ptr())) return py::str(value);
  if (PyFloat_Check(value.ptr())) return py::repr(value);  // shortest text that round-trips
  if (PyUnicode_Check(value.ptr())) return value.cast<std::string>();
  throw BadInput("keyword " + key + ": a parameter must be a bool, int, float or str, got " +
                 std::string(py::str(py::type::handle_of(value).attr("__name__"))));
}

struct Built {
  std::unique_ptr<Env> env;
  bool shaped = false;  // reward_shaping on: info carries the env's own reward
  std::map<std::string, std::string> canonical;
};

// The path of `erts env ID --set k=v` (study/env_protocol.cpp): the registry's info, the
// schema's parse with each key's place, the factory.
Built build_env(const std::string& id, const py::dict& params) {
  const envs::EnvInfo& info = envs::env_registry().info(id);  // BadInput listing the known ids
  RawParams raw;
  for (auto [k, v] : params) {
    const std::string key = py::str(k);
    raw[key] = RawValue{param_text(key, v), "keyword " + key};
  }
  ParamSet p = ParamSet::parse(info.schema, raw, "env " + id, "erts.make");
  Built b;
  for (const auto& spec : info.schema)
    if (spec.name == "reward_shaping") b.shaped = p.get_bool("reward_shaping");
  b.canonical = p.canonical();
  b.env = info.make(p);
  return b;
}

py::list schema_of(const std::string& id) {
  py::list out;
  for (const ParamSpec& s : envs::env_registry().info(id).schema) {
    py::dict d;
    d["name"] = s.name;
    d["type"] = std::string(to_string(s.type));
    d["default"] = s.def;
    d["doc"] = s.doc;
    d["choices"] = s.choices;
    d["low"] = s.lo ? py::object(py::float_(*s.lo)) : py::object(py::none());
    d["high"] = s.hi ? py::object(py::float_(*s.hi)) : py::object(py::none());
    out.append(d);
  }
  return out;
}

py::dict space_dict(const Space& s) {
  py::dict d;
  d["discrete"] = s.discrete;
  if (s.discrete) {
    d["n"] = s.n;
    return d;
  }
  std::vector<py::ssize_t> shape(s.shape.begin(), s.shape.end());
  py::array_t<float> lo(shape), hi(shape);
  // Bounds are float32 values held in double (envs/env.hpp): exact in float32.
  for (std::size_t i = 0; i < s.low.size(); ++i) {
    lo.mutable_data()[i] = static_cast<float>(s.low[i]);
    hi.mutable_data()[i] = static_cast<float>(s.high[i]);
  }
  d["shape"] = py::tuple(py::cast(shape));
  d["low"] = lo;
  d["high"] = hi;
  return d;
}

std::vector<py::ssize_t> obs_shape(const Env& e) {
  const auto& s = e.observation_space().shape;
  return {s.begin(), s.end()};
}

// ---- Actions and seeds -----------------------------------------------------------------------

std::string type_name(py::handle v) { return py::str(py::type::handle_of(v).attr("__name__")); }

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += std::to_string(a.shape(i)) + (a.ndim() == 1 || i + 1 < a.ndim() ? "," : "");
  return s + ")";
}

std::string shape_text(const std::vector<py::ssize_t>& v) {
  std::string s = "(";
  for (std::size_t i = 0; i < v.size(); ++i) s += std::to_string(v[i]) + (v.size() == 1 || i + 1 < v.size() ? "," : "");
  return s + ")";
}

bool is_numpy(py::handle v) {
  static py::handle generic = py::object(py::module_::import("numpy").attr("generic")).release();
  return py::isinstance<py::array>(v) || py::isinstance(v, generic);
}

// A Discrete(n) action: an int, or a numpy integer scalar or 0-d integer array (Gymnasium's
// Discrete.contains); a float, a bool array or a 1-element array is refused.
int discrete_action(py::handle a, int n) {
  long long v = 0;
  if (PyLong_Check(a.ptr())) {
    int overflow = 0;
    v = PyLong_AsLongLongAndOverflow(a.ptr(), &overflow);
    if (overflow != 0) v = overflow > 0 ? std::numeric_limits<long long>::max() : -1;
  } else if (is_numpy(a)) {
    py::array arr = py::array::ensure(a);
    const char kind = arr.dtype().kind();
    if (arr.ndim() != 0 || (kind != 'i' && kind != 'u'))
      throw py::type_error("a Discrete(" + std::to_string(n) + ") action must be an integer, got a " +
                           type_name(a) + " of dtype " + std::string(py::str(arr.dtype())) +
                           " and shape " + shape_text(arr));
    v = py::int_(py::reinterpret_borrow<py::object>(a)).cast<long long>();
  } else {
    throw py::type_error("a Discrete(" + std::to_string(n) + ") action must be an integer, got " +
                         std::string(py::repr(a)) + " (" + type_name(a) + ")");
  }
  if (v < 0 || v >= n)
    throw py::value_error("action " + std::string(py::repr(a)) + " out of range for Discrete(" +
                          std::to_string(n) + ")");
  return static_cast<int>(v);
}

// float32(d) as IEEE round-to-nearest gives it, nullopt where the result would be infinite or
// NaN (the env protocol's rule: a Box action is a finite float32).
std::optional<float> to_float32(double d) {
  constexpr double kRoundsToInf = 0x1.ffffffp127;  // FLT_MAX + half an ulp
  if (std::isnan(d) || std::fabs(d) >= kRoundsToInf) return std::nullopt;
  constexpr double kMax = std::numeric_limits<float>::max();
  if (d > kMax) return std::numeric_limits<float>::max();
  if (d < -kMax) return -std::numeric_limits<float>::max();
  return static_cast<float>(d);
}

// Box actions: any array-like of real numbers (float, int or bool dtype) of exactly `shape`,
// rounded to float32 (Gymnasium's Box dtype) into `out`; every value must be a finite float32.
void box_actions(py::handle a, const std::vector<py::ssize_t>& shape, std::span<float> out) {
  py::array arr = py::array::ensure(a);
  if (!arr) {
    PyErr_Clear();
    throw py::type_error("a Box action must be an array of numbers, got " + type_name(a));
  }
  const char kind = arr.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u' && kind != 'b')
    throw py::type_error("a Box action must hold real numbers, got dtype " +
                         std::string(py::str(arr.dtype())) + " (" + type_name(a) + ")");
  bool same = arr.ndim() == static_cast<py::ssize_t>(shape.size());
  for (std::size_t i = 0; same && i < shape.size(); ++i) same = arr.shape(i) == shape[i];
  if (!same) throw py::value_error("action has shape " + shape_text(arr) + ", expected " + shape_text(shape));
  if (kind == 'f' && arr.itemsize() == 4 && (arr.flags() & py::array::c_style)) {
    const float* p = static_cast<const float*>(arr.data());
    for (std::size_t i = 0; i < out.size(); ++i) {
      if (!std::isfinite(p[i]))
        throw py::value_error("action[" + std::to_string(i) + "] = " + std::to_string(p[i]) +
                              " is not a finite float32");
      out[i] = p[i];
    }
    return;
  }
  auto d = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(arr);
  if (!d) throw py::error_already_set();
  const double* p = d.data();
  for (std::size_t i = 0; i < out.size(); ++i) {
    const std::optional<float> f = to_float32(p[i]);
    if (!f) {
      char buf[40];
      std::snprintf(buf, sizeof buf, "%.17g", p[i]);
      throw py::value_error("action[" + std::to_string(i) + "] = " + buf + " is not a finite float32");
    }
    out[i] = *f;
  }
}

// Gymnasium's seed: None or an int >= 0 (numpy's SeedSequence refuses negatives); here below
// 2**64, the C++ generator's seed type.
std::optional<std::uint64_t> seed_of(py::handle s) {
  if (s.is_none()) return std::nullopt;
  if (PyBool_Check(s.ptr()) || !(PyLong_Check(s.ptr()) || (is_numpy(s) && PyIndex_Check(s.ptr()))))
    throw py::type_error("seed must be a non-negative integer or None, got " + std::string(py::repr(s)) +
                         " (" + type_name(s) + ")");
  py::int_ v(py::reinterpret_borrow<py::object>(s));
  if (PyObject_RichCompareBool(v.ptr(), py::int_(0).ptr(), Py_LT) == 1)
    throw py::value_error("seed must be a non-negative integer, got " + std::string(py::repr(s)));
  const unsigned long long u = PyLong_AsUnsignedLongLong(v.ptr());
  if (PyErr_Occurred()) {
    PyErr_Clear();
    throw py::value_error("seed must be below 2**64, got " + std::string(py::repr(s)));
  }
  return static_cast<std::uint64_t>(u);
}

// The env's generator state as numpy's PCG64 bit_generator.state dict
// (numpy/random/_pcg64.pyx): state and increment as Python ints, the buffered 32-bit half.
py::dict pcg64_state(const rng::Generator& g) {
  const std::vector<std::int64_t> w = g.save();
  auto u128 = [](std::int64_t hi, std::int64_t lo) {
    py::int_ h(static_cast<std::uint64_t>(hi)), l(static_cast<std::uint64_t>(lo));
    return py::reinterpret_steal<py::object>(
        PyNumber_Or(py::reinterpret_steal<py::object>(PyNumber_Lshift(h.ptr(), py::int_(64).ptr())).ptr(),
                    l.ptr()));
  };
  py::dict st;
  st["state"] = u128(w[0], w[1]);
  st["inc"] = u128(w[2], w[3]);
  py::dict d;
  d["bit_generator"] = "PCG64";
  d["state"] = st;
  d["has_uint32"] = static_cast<int>(w[4]);
  d["uinteger"] = static_cast<std::uint32_t>(w[5]);
  return d;
}

// CarRacing's frame (car_racing_render.hpp), through an observation wrapper if there is one.
const envs::box2d::CarRacingEnv* car_racing(const Env& e) {
  if (auto* w = dynamic_cast<const envs::ImageObsWrapper*>(&e)) return car_racing(w->inner());
  return dynamic_cast<const envs::box2d::CarRacingEnv*>(&e);
}

// ---- One env ---------------------------------------------------------------------------------

class PyEnv {
 public:
  PyEnv(const std::string& id, const py::dict& params) : id_(id) {
    Built b = build_env(id, params);
    env_ = std::move(b.env);
    shaped_ = b.shaped;
    canonical_ = std::move(b.canonical);
    shape_ = obs_shape(*env_);
    obs_.resize(env_->observation_space().flat_size());
    if (!env_->action_space().discrete) {
      act_.resize(env_->action_space().flat_size());
      act_shape_.assign(env_->action_space().shape.begin(), env_->action_space().shape.end());
    }
  }

  py::array reset(py::handle seed) {
    const std::optional<std::uint64_t> s = seed_of(seed);
    Env& e = live();
    e.reset(s, obs_);
    ever_reset_ = true;
    return obs_array();
  }

  py::tuple step(py::handle action) {
    Env& e = live();
    if (!ever_reset_) throw std::logic_error(id_ + ": step before the first reset");
    if (e.needs_reset())
      throw std::logic_error(id_ + ": the episode has ended (terminated or truncated): reset first");
    envs::StepResult r;
    if (e.action_space().discrete) {
      r = e.step(discrete_action(action, e.action_space().n), obs_);
    } else {
      box_actions(action, act_shape_, act_);
      r = e.step(std::span<const float>(act_), obs_);
    }
    py::dict info;
    if (shaped_) info["true_reward"] = r.true_reward;
    return py::make_tuple(obs_array(), r.reward, r.terminated, r.truncated, info);
  }

  py::array render() const {
    const Env& e = live();
    const auto* car = car_racing(e);
    if (!car)
      throw py::type_error(id_ + " has no frame to render: only CarRacing-v3 draws one in erts "
                                 "(its observation, Gymnasium's state_pixels)");
    if (!ever_reset_) throw std::logic_error(id_ + ": render before the first reset");
    py::array_t<std::uint8_t> out({96, 96, 3});
    std::span<std::uint8_t, 96 * 96 * 3> frame(out.mutable_data(), 96 * 96 * 3);
    if (car->physics().config().fast_render) envs::box2d::render_car_racing_state_fast(car->physics(), frame);
    else envs::box2d::render_car_racing_state(car->physics(), frame);
    return out;
  }

  void close() { env_.reset(); }
  bool closed() const { return !env_; }
  bool can_render() const { return env_ && car_racing(*env_); }

  const std::string& id() const { return id_; }
  py::dict observation_space() const { return space_dict(live().observation_space()); }
  py::dict action_space() const { return space_dict(live().action_space()); }
  int max_episode_steps() const { return live().max_episode_steps(); }
  int elapsed_steps() const { return live().elapsed_steps(); }
  bool needs_reset() const { return live().needs_reset(); }
  const std::map<std::string, std::string>& params() const { return canonical_; }
  py::dict generator_state() const { return pcg64_state(live().generator()); }

 private:
  Env& live() const {
    if (!env_) throw std::logic_error(id_ + ": the env is closed");
    return *env_;
  }
  py::array obs_array() const {
    py::array_t<float> a(shape_);
    std::memcpy(a.mutable_data(), obs_.data(), obs_.size() * sizeof(float));
    return a;
  }

  std::string id_;
  std::unique_ptr<Env> env_;
  bool shaped_ = false;
  bool ever_reset_ = false;
  std::map<std::string, std::string> canonical_;
  std::vector<py::ssize_t> shape_, act_shape_;
  std::vector<float> obs_, act_;
};

// ---- N envs stepped by one call --------------------------------------------------------------

// Gymnasium 1.x's vector autoreset (gymnasium/vector/vector_env.py, AutoresetMode):
//   next_step  the step after an episode's last one resets that env (no seed: its generator goes
//              on) and returns its reset observation with reward 0 and both flags false
//   same_step  an env whose episode ends is reset in the same step; the returned observation is
//              the reset one and the last one is in info["final_obs"] (mask "_final_obs")
// The returned arrays are the same preallocated numpy arrays every step, overwritten in place.
class PyVecEnv {
 public:
  PyVecEnv(const std::string& id, int num_envs, const py::dict& params, const std::string& mode)
      : id_(id) {
    if (num_envs < 1) throw BadInput("num_envs must be at least 1, got " + std::to_string(num_envs));
    if (mode == "same_step") same_step_ = true;
    else if (mode != "next_step")
      throw BadInput("autoreset_mode must be 'next_step' or 'same_step', got '" + mode + "'");
    for (int i = 0; i < num_envs; ++i) {
      Built b = build_env(id, params);
      shaped_ = b.shaped;
      canonical_ = std::move(b.canonical);
      envs_.push_back(std::move(b.env));
    }
    const Env& e0 = *envs_[0];
    obs_size_ = e0.observation_space().flat_size();
    std::vector<py::ssize_t> shape{num_envs};
    for (int d : e0.observation_space().shape) shape.push_back(d);
    obs_ = py::array_t<float>(shape);
    final_obs_ = py::array_t<float>(shape);
    std::fill_n(obs_.mutable_data(), obs_.size(), 0.0f);
    std::fill_n(final_obs_.mutable_data(), final_obs_.size(), 0.0f);
    rew_ = py::array_t<double>(num_envs);
    true_rew_ = py::array_t<double>(num_envs);
    term_ = py::array_t<bool>(num_envs);
    trunc_ = py::array_t<bool>(num_envs);
    final_mask_ = py::array_t<bool>(num_envs);
    all_ = py::array_t<bool>(num_envs);
    for (int i = 0; i < num_envs; ++i) {
      rew_.mutable_data()[i] = true_rew_.mutable_data()[i] = 0.0;
      term_.mutable_data()[i] = trunc_.mutable_data()[i] = final_mask_.mutable_data()[i] = false;
      all_.mutable_data()[i] = true;
    }
    autoreset_.assign(num_envs, 0);
    const auto& as = e0.action_space();
    if (!as.discrete) {
      act_shape_ = {num_envs};
      for (int d : as.shape) act_shape_.push_back(d);
      act_.resize(static_cast<std::size_t>(num_envs) * as.flat_size());
    } else {
      dis_.resize(num_envs);
    }
  }

  // seeds: one per env (None: no seed), already expanded by the Python layer.
  py::tuple reset(const std::vector<py::object>& seeds) {
    live();
    const std::size_t n = envs_.size();
    if (seeds.size() != n)
      throw py::value_error("reset needs " + std::to_string(n) + " seeds, got " + std::to_string(seeds.size()));
    std::vector<std::optional<std::uint64_t>> s;
    for (const auto& x : seeds) s.push_back(seed_of(x));
    float* obs = obs_.mutable_data();
    {
      py::gil_scoped_release nogil;
      for (std::size_t i = 0; i < n; ++i) {
        envs_[i]->reset(s[i], std::span<float>(obs + i * obs_size_, obs_size_));
        autoreset_[i] = 0;
      }
    }
    ever_reset_ = true;
    return py::make_tuple(obs_, py::dict());
  }

  py::tuple step(py::handle actions) {
    live();
    if (!ever_reset_) throw std::logic_error(id_ + " vector: step before the first reset");
    const std::size_t n = envs_.size();
    const auto& as = envs_[0]->action_space();
    if (as.discrete) discrete_actions(actions, as.n);
    else box_actions(actions, act_shape_, act_);
    const int adim = as.discrete ? 0 : as.flat_size();
    float* obs = obs_.mutable_data();
    float* fin = final_obs_.mutable_data();
    double* rew = rew_.mutable_data();
    double* true_rew = true_rew_.mutable_data();
    bool* term = term_.mutable_data();
    bool* trunc = trunc_.mutable_data();
    bool* mask = final_mask_.mutable_data();
    bool any_final = false;
    {
      py::gil_scoped_release nogil;
      // A Box space's envs that step this call step together (Env::step_all: walkers in
      // lockstep), with the bits of stepping one by one; the others reset first, as below.
      if (!as.discrete) {
        stepping_.clear();
        step_acts_.clear();
        step_obs_.clear();
        for (std::size_t i = 0; i < n; ++i) {
          if (!same_step_ && autoreset_[i]) continue;
          stepping_.push_back(envs_[i].get());
          step_acts_.emplace_back(act_.data() + i * adim, static_cast<std::size_t>(adim));
          step_obs_.emplace_back(obs + i * obs_size_, obs_size_);
        }
        step_results_.resize(stepping_.size());
        Env::step_all(stepping_, step_acts_, step_obs_, step_results_);
      }
      std::size_t stepped = 0;
      for (std::size_t i = 0; i < n; ++i) {
        Env& e = *envs_[i];
        const std::span<float> o(obs + i * obs_size_, obs_size_);
        if (!same_step_ && autoreset_[i]) {
          e.reset(std::nullopt, o);
          rew[i] = true_rew[i] = 0.0;
          term[i] = trunc[i] = false;
          autoreset_[i] = 0;
          continue;
        }
        const envs::StepResult r = as.discrete ? e.step(dis_[i], o) : step_results_[stepped++];
        rew[i] = r.reward;
        true_rew[i] = r.true_reward;
        term[i] = r.terminated;
        trunc[i] = r.truncated;
        const bool ended = r.terminated || r.truncated;
        if (!same_step_) {
          autoreset_[i] = ended ? 1 : 0;
        } else {
          mask[i] = ended;
          if (ended) {
            std::memcpy(fin + i * obs_size_, o.data(), obs_size_ * sizeof(float));
            e.reset(std::nullopt, o);
            any_final = true;
          }
        }
      }
    }
    py::dict info;
    if (shaped_) {
      info["true_reward"] = true_rew_;
      info["_true_reward"] = all_;
    }
    if (any_final) {
      info["final_obs"] = final_obs_;
      info["_final_obs"] = final_mask_;
      info["final_info"] = py::dict();
      info["_final_info"] = final_mask_;
    }
    return py::make_tuple(obs_, rew_, term_, trunc_, info);
  }

  void close() { envs_.clear(); }
  bool closed() const { return envs_.empty(); }
  int num_envs() const { return static_cast<int>(autoreset_.size()); }
  py::dict observation_space() const { return space_dict(live().observation_space()); }
  py::dict action_space() const { return space_dict(live().action_space()); }
  int max_episode_steps() const { return live().max_episode_steps(); }
  const std::map<std::string, std::string>& params() const { return canonical_; }
  bool same_step() const { return same_step_; }

 private:
  const Env& live() const {
    if (envs_.empty()) throw std::logic_error(id_ + " vector: the env is closed");
    return *envs_[0];
  }

  // num_envs integers in [0, n): an int array-like of shape (num_envs,).
  void discrete_actions(py::handle a, int n) {
    // The common case first, without converting: a C-contiguous int64 array of the shape.
    if (py::isinstance<py::array_t<std::int64_t>>(a)) {
      auto arr = py::reinterpret_borrow<py::array_t<std::int64_t>>(a);
      if (arr.ndim() == 1 && arr.shape(0) == static_cast<py::ssize_t>(dis_.size()) &&
          (arr.flags() & py::array::c_style)) {
        const std::int64_t* v = arr.data();
        for (std::size_t i = 0; i < dis_.size(); ++i) {
          if (v[i] < 0 || v[i] >= n)
            throw py::value_error("actions[" + std::to_string(i) + "] = " + std::to_string(v[i]) +
                                  " out of range for Discrete(" + std::to_string(n) + ")");
          dis_[i] = static_cast<int>(v[i]);
        }
        return;
      }
    }
    py::array arr = py::array::ensure(a);
    if (!arr) {
      PyErr_Clear();
      throw py::type_error("Discrete(" + std::to_string(n) + ") actions must be an integer array, got " +
                           type_name(a));
    }
    const char kind = arr.dtype().kind();
    if (kind != 'i' && kind != 'u')
      throw py::type_error("Discrete(" + std::to_string(n) + ") actions must be integers, got dtype " +
                           std::string(py::str(arr.dtype())));
    const std::vector<py::ssize_t> want{static_cast<py::ssize_t>(dis_.size())};
    if (arr.ndim() != 1 || arr.shape(0) != want[0])
      throw py::value_error("actions have shape " + shape_text(arr) + ", expected " + shape_text(want));
    auto v = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(arr);
    if (!v) throw py::error_already_set();
    if (kind == 'u' && arr.itemsize() == 8) {  // uint64 above int64's range wraps negative
      const std::uint64_t* u = static_cast<const std::uint64_t*>(arr.data());
      for (py::ssize_t i = 0; i < arr.shape(0); ++i)
        if (u[i] >= static_cast<std::uint64_t>(n))
          throw py::value_error("actions[" + std::to_string(i) + "] = " + std::to_string(u[i]) +
                                " out of range for Discrete(" + std::to_string(n) + ")");
    }
    for (std::size_t i = 0; i < dis_.size(); ++i) {
      const std::int64_t x = v.data()[i];
      if (x < 0 || x >= n)
        throw py::value_error("actions[" + std::to_string(i) + "] = " + std::to_string(x) +
                              " out of range for Discrete(" + std::to_string(n) + ")");
      dis_[i] = static_cast<int>(x);
    }
  }

  std::string id_;
  std::vector<std::unique_ptr<Env>> envs_;
  bool shaped_ = false, same_step_ = false, ever_reset_ = false;
  std::map<std::string, std::string> canonical_;
  int obs_size_ = 0;
  py::array_t<float> obs_, final_obs_;
  py::array_t<double> rew_, true_rew_;
  py::array_t<bool> term_, trunc_, final_mask_, all_;
  std::vector<std::uint8_t> autoreset_;
  std::vector<py::ssize_t> act_shape_;
  std::vector<float> act_;
  std::vector<int> dis_;
  // A Box step's envs that step, their actions, observations and results (Env::step_all).
  std::vector<Env*> stepping_;
  std::vector<std::span<const float>> step_acts_;
  std::vector<std::span<float>> step_obs_;
  std::vector<envs::StepResult> step_results_;
};

// ---- The C++ reference loop ------------------------------------------------------------------

// bench/envs_bench.cpp's loop, for python/bench_envs.py: `steps` steps of one env through
// Env::step (one virtual call a step), random actions pre-drawn from the project's numpy
// Generator (4096 of them, cycled), reset on terminated/truncated. Returns the seconds taken.
double cpp_env_loop(const std::string& id, const py::dict& params, std::int64_t steps, std::uint64_t seed) {
  if (steps < 1) throw BadInput("steps must be at least 1");
  Built b = build_env(id, params);
  Env& env = *b.env;
  constexpr int kActions = 4096;
  const auto& as = env.action_space();
  const int dim = as.flat_size();
  std::vector<float> obs(env.observation_space().flat_size());
  std::vector<int> discrete(kActions);
  std::vector<float> box(static_cast<std::size_t>(kActions) * dim);
  rng::Generator g(seed);
  for (int i = 0; i < kActions; ++i) {
    if (as.discrete) discrete[i] = static_cast<int>(g.integers(0, as.n));
    else
      for (int k = 0; k < dim; ++k) box[i * dim + k] = static_cast<float>(g.uniform(as.low[k], as.high[k]));
  }
  py::gil_scoped_release nogil;
  const auto t0 = std::chrono::steady_clock::now();
  env.reset(seed, obs);
  double sum = 0;
  for (std::int64_t t = 0; t < steps; ++t) {
    if (env.needs_reset()) env.reset(std::nullopt, obs);
    const std::size_t i = static_cast<std::size_t>(t) & (kActions - 1);
    const auto r = as.discrete ? env.step(discrete[i], obs)
                               : env.step(std::span<const float>(&box[i * dim], dim), obs);
    sum += r.reward;
  }
  const auto t1 = std::chrono::steady_clock::now();
  volatile double sink = sum;  // keeps the loop's work observable
  (void)sink;
  return std::chrono::duration<double>(t1 - t0).count();
}

// ---- A study folder --------------------------------------------------------------------------

// The per-trial metric keys of tables/trials.csv (reports::trials_csv_metrics), from the report
// spec parsed as write_report parses it (its titles' "{seeds}" do not name metrics, so they are
// left as stored).
std::vector<reports::Metric> report_metrics(const StudyResults& r) {
  reports::ReportSpec spec;
  try {
    spec = reports::parse_report_spec(r.metrics, r.report);
  } catch (const reports::BadSpec& e) {
    throw BadInput(r.manifest_path.empty() ? std::string(e.what()) : r.manifest_path + ": " + e.what());
  }
  return reports::trials_csv_metrics(spec);
}

template <class T>
py::array_t<T> to_array(const std::vector<T>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  if (!v.empty()) std::memcpy(a.mutable_data(), v.data(), v.size() * sizeof(T));
  return a;
}

// Columns (dicts of lists and numpy arrays) for the pandas layer: trials, metrics (the rows of
// tables/trials.csv, in its order) and curves (long form; trial and curve as category codes).
py::dict load_study(const std::string& dir) {
  const StudyResults r = study::load_results(dir);
  const std::vector<const TrialResult*> trials = reports::trials_in_design_order(r);

  py::dict meta;
  meta["study"] = r.study;
  meta["title"] = r.title;
  meta["manifest_path"] = r.manifest_path;
  meta["manifest_text"] = r.manifest_text;
  meta["cells"] = r.cells;
  meta["metrics"] = py::str(r.metrics.dump());
  meta["report"] = py::str(r.report.dump());
  meta["provenance"] = r.provenance;

  std::vector<std::string> ids, cell_ids, cells, statuses, errors, digests, configs;
  std::vector<std::uint64_t> seeds;
  std::vector<double> walls;
  std::vector<std::int64_t> steps;
  std::set<std::string> factor_names;
  for (const TrialResult* t : trials)
    for (const auto& [k, v] : t->factors) factor_names.insert(k);
  std::map<std::string, std::vector<std::string>> factors;
  for (const TrialResult* t : trials) {
    ids.push_back(t->trial_id);
    cell_ids.push_back(t->cell_id);
    cells.push_back(t->cell);
    seeds.push_back(t->seed);
    statuses.push_back(t->status);
    errors.push_back(t->error);
    digests.push_back(t->digest);
    walls.push_back(t->wall_s);
    steps.push_back(t->env_steps);
    configs.push_back(t->config.dump());
    for (const std::string& f : factor_names) {
      auto it = t->factors.find(f);
      factors[f].push_back(it == t->factors.end() ? std::string() : it->second);
    }
  }
  py::dict tr;
  tr["trial_id"] = ids;
  tr["cell_id"] = cell_ids;
  tr["cell"] = cells;
  tr["seed"] = to_array(seeds);
  tr["status"] = statuses;
  tr["error"] = errors;
  tr["digest"] = digests;
  tr["wall_s"] = to_array(walls);
  tr["env_steps"] = to_array(steps);
  tr["config"] = configs;
  py::dict fac;
  for (const auto& [k, v] : factors) fac[py::str(k)] = v;

  // tables/trials.csv's rows: reports::trial_metrics, the function write_report calls.
  const std::vector<reports::TrialMetric> tm = reports::trial_metrics(r, report_metrics(r));
  std::vector<std::string> m_trial, m_metric;
  std::vector<double> m_value;
  for (const auto& m : tm) {
    m_trial.push_back(m.trial->trial_id);
    m_metric.push_back(m.metric);
    m_value.push_back(m.value);
  }
  py::dict me;
  me["trial_id"] = m_trial;
  me["metric"] = m_metric;
  me["value"] = to_array(m_value);

  std::vector<std::string> curve_names;
  std::map<std::string, std::int32_t> curve_code;
  std::vector<std::int32_t> c_trial, c_curve;
  std::vector<double> c_x, c_y;
  for (std::size_t ti = 0; ti < trials.size(); ++ti)
    for (const auto& [name, s] : trials[ti]->log.curves()) {
      auto [it, fresh] = curve_code.emplace(name, static_cast<std::int32_t>(curve_names.size()));
      if (fresh) curve_names.push_back(name);
      for (std::size_t k = 0; k < s.x.size(); ++k) {
        c_trial.push_back(static_cast<std::int32_t>(ti));
        c_curve.push_back(it->second);
        c_x.push_back(s.x[k]);
        c_y.push_back(s.y[k]);
      }
    }
  py::dict cu;
  cu["trial_code"] = to_array(c_trial);
  cu["curve_code"] = to_array(c_curve);
  cu["curve_names"] = curve_names;
  cu["x"] = to_array(c_x);
  cu["y"] = to_array(c_y);

  py::dict out;
  out["meta"] = meta;
  out["trials"] = tr;
  out["factors"] = fac;
  out["metrics"] = me;
  out["curves"] = cu;
  return out;
}

}  // namespace
}  // namespace erts::python

PYBIND11_MODULE(_erts, m) {
  using namespace erts;
  using namespace erts::python;
  m.doc() = "erts's C++ core: envs, vector envs and study stores (docs/python.md)";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const BadInput& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const std::logic_error& e) {
      // invalid_argument and its kin are ValueError in pybind11's own mapping; an env used in
      // the wrong state (closed, not reset) is a RuntimeError.
      if (dynamic_cast<const std::invalid_argument*>(&e) || dynamic_cast<const std::domain_error*>(&e) ||
          dynamic_cast<const std::length_error*>(&e))
        PyErr_SetString(PyExc_ValueError, e.what());
      else
        PyErr_SetString(PyExc_RuntimeError, e.what());
    }
  });

  m.def("env_ids", [] { return envs::env_registry().ids(); }, "Every registered env id, in registry order");
  m.def("env_doc", [](const std::string& id) { return envs::env_registry().info(id).doc; },
        py::arg("env_id"));
  m.def("env_schema", &schema_of, py::arg("env_id"), "The env's parameter schema (envs/registry.hpp)");

  py::class_<PyEnv>(m, "Env")
      .def(py::init<const std::string&, const py::dict&>(), py::arg("env_id"), py::arg("params"))
      .def("reset", &PyEnv::reset, py::arg("seed") = py::none())
      .def("step", &PyEnv::step, py::arg("action"))
      .def("render", &PyEnv::render)
      .def("close", &PyEnv::close)
      .def_property_readonly("closed", &PyEnv::closed)
      .def_property_readonly("can_render", &PyEnv::can_render)
      .def_property_readonly("id", &PyEnv::id)
      .def_property_readonly("observation_space", &PyEnv::observation_space)
      .def_property_readonly("action_space", &PyEnv::action_space)
      .def_property_readonly("max_episode_steps", &PyEnv::max_episode_steps)
      .def_property_readonly("elapsed_steps", &PyEnv::elapsed_steps)
      .def_property_readonly("needs_reset", &PyEnv::needs_reset)
      .def_property_readonly("params", &PyEnv::params)
      .def("generator_state", &PyEnv::generator_state);

  py::class_<PyVecEnv>(m, "VecEnv")
      .def(py::init<const std::string&, int, const py::dict&, const std::string&>(), py::arg("env_id"),
           py::arg("num_envs"), py::arg("params"), py::arg("autoreset_mode"))
      .def("reset", &PyVecEnv::reset, py::arg("seeds"))
      .def("step", &PyVecEnv::step, py::arg("actions"))
      .def("close", &PyVecEnv::close)
      .def_property_readonly("closed", &PyVecEnv::closed)
      .def_property_readonly("num_envs", &PyVecEnv::num_envs)
      .def_property_readonly("observation_space", &PyVecEnv::observation_space)
      .def_property_readonly("action_space", &PyVecEnv::action_space)
      .def_property_readonly("max_episode_steps", &PyVecEnv::max_episode_steps)
      .def_property_readonly("params", &PyVecEnv::params)
      .def_property_readonly("same_step", &PyVecEnv::same_step);

  m.def("cpp_env_loop", &cpp_env_loop, py::arg("env_id"), py::arg("params"), py::arg("steps"),
        py::arg("seed") = 0, "Seconds for `steps` random-action steps of one env in C++ (bench)");
  m.def("load_study", &load_study, py::arg("dir"), "A study folder's store as columns");
}
