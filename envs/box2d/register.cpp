// Registration of the Box2D family under their Gymnasium ids (gymnasium/envs/__init__.py at
// 3f0476a8c): the walker's `hardcore` and the lander's `continuous` are fixed by the id.
#include <memory>
#include <optional>
#include <string>

#include "envs/box2d/bipedal_walker_env.hpp"
#include "envs/box2d/car_racing_env.hpp"
#include "envs/image_wrappers.hpp"
#include "envs/box2d/lunar_lander_env.hpp"
#include "envs/registry.hpp"

namespace erts::envs {

namespace {

ParamSpec max_steps_spec(int gymnasium_default) {
  ParamSpec p;
  p.name = "max_episode_steps";
  p.type = ParamType::Int;
  p.def = std::to_string(gymnasium_default);
  p.lo = 0;
  p.doc = "TimeLimit truncation; default " + p.def +
          " as registered in gymnasium/envs/__init__.py; 0: no limit";
  return p;
}

ParamSpec typed_spec(std::string name, ParamType type, std::string def, std::string doc) {
  ParamSpec p;
  p.name = std::move(name);
  p.type = type;
  p.def = std::move(def);
  p.doc = std::move(doc);
  return p;
}

Schema lander_schema() {
  Schema s{max_steps_spec(1000)};
  ParamSpec g = typed_spec("gravity", ParamType::Double, "-10.0",
                           "m/s^2 along y; Gymnasium asserts -12 < gravity < 0 (lunar_lander.py:231)");
  g.lo = -12.0;
  g.hi = 0.0;
  g.lo_open = g.hi_open = true;
  s.push_back(g);
  s.push_back(typed_spec("enable_wind", ParamType::Bool, "false",
                         "apply wind force and turbulence torque while no leg touches the ground"));
  s.push_back(typed_spec("wind_power", ParamType::Double, "15.0",
                         "max wind force; Gymnasium recommends [0, 20] (warns outside)"));
  s.push_back(typed_spec("turbulence_power", ParamType::Double, "1.5",
                         "max turbulence torque; Gymnasium recommends [0, 2] (warns outside)"));
  return s;
}

ParamSpec int_spec(std::string name, std::string def, double lo, std::optional<double> hi, std::string doc) {
  ParamSpec p = typed_spec(std::move(name), ParamType::Int, std::move(def), std::move(doc));
  p.lo = lo;
  p.hi = hi;
  return p;
}

box2d::LunarLanderConfig lander_config(const ParamSet& p, bool continuous) {
  box2d::LunarLanderConfig c;
  c.continuous = continuous;
  c.gravity = p.get_double("gravity");
  c.enable_wind = p.get_bool("enable_wind");
  c.wind_power = p.get_double("wind_power");
  c.turbulence_power = p.get_double("turbulence_power");
  return c;
}

// CarRacing.__init__'s arguments (car_racing.py lines 232-238); render_mode and verbose are not
// parameters (the observation is always the state_pixels frame: see car_racing_env.hpp).
Schema car_racing_schema() {
  Schema s{max_steps_spec(1000)};
  s.push_back(typed_spec("continuous", ParamType::Bool, "true",
                         "Box(3) actions (steer, gas, brake) if true, else Discrete(5) "
                         "(nothing, right, left, gas, brake)"));
  s.push_back(typed_spec("domain_randomize", ParamType::Bool, "false",
                         "random road, background and grass colours drawn at every reset"));
  s.push_back(typed_spec("lap_complete_percent", ParamType::Double, "0.95",
                         "fraction of the tiles visited before reaching tile 0 again ends the lap"));
  ParamSpec render = typed_spec("render", ParamType::Enum, "exact",
                                "exact: Gymnasium's pixels (a 1000x800 canvas shrunk to 96x96); fast: each "
                                "polygon's exact area coverage straight into the 96x96 frame (differs at "
                                "edges: docs/fidelity.md, CarRacing-v3)");
  render.choices = {"exact", "fast"};
  s.push_back(render);
  // Observation wrappers (envs/image_wrappers.hpp): off by default, so the env is Gymnasium's.
  s.push_back(int_spec("frame_skip", "1", 1, std::nullopt,
                       "repeat each action on this many frames, rewards summed (1: off)"));
  s.push_back(typed_spec("grayscale", ParamType::Bool, "false",
                         "0.299 R + 0.587 G + 0.114 B, rounded (GrayscaleObservation)"));
  s.push_back(int_spec("resize", "0", 0, 96,
                       "shrink the frame to resize x resize by area averaging (ResizeObservation, "
                       "INTER_AREA); 0: keep 96 x 96"));
  s.push_back(int_spec("frame_stack", "1", 1, 16,
                       "the last n frames along the channel axis (FrameStackObservation, channels "
                       "last); 1: off"));
  return s;
}

}  // namespace

void register_box2d_envs(EnvRegistry& r) {
  using box2d::BipedalWalkerEnv;
  using box2d::LunarLanderEnv;
  const std::string walker_doc = "gymnasium/envs/box2d/bipedal_walker.py (Gymnasium 3f0476a8c)";
  const std::string lander_doc = "gymnasium/envs/box2d/lunar_lander.py (Gymnasium 3f0476a8c)";
  r.add({"BipedalWalker-v3", walker_doc, Schema{max_steps_spec(1600)},
         [](const ParamSet& p) -> std::unique_ptr<Env> {
           return std::make_unique<BipedalWalkerEnv>(false, static_cast<int>(p.get_int("max_episode_steps")));
         },
         actions(false)});
  r.add({"BipedalWalkerHardcore-v3", walker_doc + ", hardcore=True", Schema{max_steps_spec(2000)},
         [](const ParamSet& p) -> std::unique_ptr<Env> {
           return std::make_unique<BipedalWalkerEnv>(true, static_cast<int>(p.get_int("max_episode_steps")));
         },
         actions(false)});
  r.add({"LunarLander-v3", lander_doc, lander_schema(),
         [](const ParamSet& p) -> std::unique_ptr<Env> {
           return std::make_unique<LunarLanderEnv>(lander_config(p, false),
                                                   static_cast<int>(p.get_int("max_episode_steps")));
         },
         actions(true)});
  r.add({"LunarLanderContinuous-v3", lander_doc + ", continuous=True", lander_schema(),
         [](const ParamSet& p) -> std::unique_ptr<Env> {
           return std::make_unique<LunarLanderEnv>(lander_config(p, true),
                                                   static_cast<int>(p.get_int("max_episode_steps")));
         },
         actions(false)});
  r.add({"CarRacing-v3", "gymnasium/envs/box2d/car_racing.py (Gymnasium 3f0476a8c); render exact: Gymnasium's 96x96 frame pixel for pixel, the reward counter drawn",
         car_racing_schema(), [](const ParamSet& p) -> std::unique_ptr<Env> {
           box2d::CarRacingConfig c;
           c.continuous = p.get_bool("continuous");
           c.domain_randomize = p.get_bool("domain_randomize");
           c.lap_complete_percent = p.get_double("lap_complete_percent");
           c.fast_render = p.get_string("render") == "fast";
           auto env = std::make_unique<box2d::CarRacingEnv>(c, static_cast<int>(p.get_int("max_episode_steps")));
           const ImageWrapperConfig w{.frame_skip = static_cast<int>(p.get_int("frame_skip")),
                                      .grayscale = p.get_bool("grayscale"),
                                      .resize = static_cast<int>(p.get_int("resize")),
                                      .frame_stack = static_cast<int>(p.get_int("frame_stack"))};
           if (!w.active()) return env;
           return std::make_unique<ImageObsWrapper>(std::move(env), w);
         },
         [](const ParamSet& p) { return actions(!p.get_bool("continuous"))(p); }});
}

}  // namespace erts::envs
