// Registration of the classic-control family under their Gymnasium ids.
#include "envs/classic/acrobot.hpp"
#include "envs/classic/cartpole.hpp"
#include "envs/classic/continuous_mountain_car.hpp"
#include "envs/classic/mountain_car.hpp"
#include "envs/classic/pendulum.hpp"
#include "envs/registry.hpp"

namespace erts::envs {

void register_classic_envs(EnvRegistry& r) {
  using namespace classic;
  r.add({"CartPole-v1", "gymnasium/envs/classic_control/cartpole.py (Gymnasium 3f0476a8c)",
         CartPoleConfig::schema(), [](const ParamSet& p) -> std::unique_ptr<Env> {
           return std::make_unique<CartPole>(CartPoleConfig::from(p));
         },
         actions(true)});
  r.add({"MountainCar-v0", "gymnasium/envs/classic_control/mountain_car.py (Gymnasium 3f0476a8c)",
         MountainCarConfig::schema(), [](const ParamSet& p) -> std::unique_ptr<Env> {
           return std::make_unique<MountainCar>(MountainCarConfig::from(p));
         },
         actions(true)});
  r.add({"MountainCarContinuous-v0",
         "gymnasium/envs/classic_control/continuous_mountain_car.py (Gymnasium 3f0476a8c)",
         ContinuousMountainCarConfig::schema(), [](const ParamSet& p) -> std::unique_ptr<Env> {
           return std::make_unique<ContinuousMountainCar>(ContinuousMountainCarConfig::from(p));
         },
         actions(false)});
  r.add({"Acrobot-v1", "gymnasium/envs/classic_control/acrobot.py (Gymnasium 3f0476a8c)",
         AcrobotConfig::schema(), [](const ParamSet& p) -> std::unique_ptr<Env> {
           return std::make_unique<Acrobot>(AcrobotConfig::from(p));
         },
         actions(true)});
  r.add({"Pendulum-v1", "gymnasium/envs/classic_control/pendulum.py (Gymnasium 3f0476a8c)",
         PendulumConfig::schema(), [](const ParamSet& p) -> std::unique_ptr<Env> {
           return std::make_unique<Pendulum>(PendulumConfig::from(p));
         },
         actions(false)});
}

}  // namespace erts::envs
