// `fixed`: a constant Boltzmann temperature (paper Tables 1-2, "Fixed tau").
#pragma once
#include "components/registry.hpp"
#include "components/temperature/temperature.hpp"

namespace erts {

class FixedTemperature final : public Temperature {
 public:
  struct Config {
    double tau = 1.0;  // > 0; Table 1 uses 0.1 and 1.0, Table 2 0.5 and 2.0
    bool operator==(const Config&) const = default;
    static Config from(const ParamSet& p);
  };
  static ComponentInfo info();

  explicit FixedTemperature(const Config& c) : c_(c) {}
  double tau() const override { return c_.tau; }
  bool checkpointable() const override { return true; }  // stateless

 private:
  Config c_;
};

}  // namespace erts
