// The `rmsprop` optimizer plugin: hyperparameter specs and factory (the class is in rmsprop.hpp).
#include "rmsprop.hpp"

#include <onsac/plugin_sdk.hpp>

#include <cmath>
#include <memory>

namespace {

using onsac::sdk::bool_param;
using onsac::sdk::float_param;

constexpr onsac_param_spec kParams[] = {
    float_param("learning_rate", 1e-3, 0.0, HUGE_VAL, ONSAC_PARAM_MIN_EXCLUSIVE, "step size"),
    float_param("decay", 0.9, 0.0, 1.0, ONSAC_PARAM_MAX_EXCLUSIVE,
                "decay of the mean of squared gradients"),
    float_param("eps", 1e-8, 0.0, HUGE_VAL, ONSAC_PARAM_MIN_EXCLUSIVE, "denominator stabiliser"),
    bool_param("eps_in_sqrt", true,
               "true: g / sqrt(nu + eps) (optax); false: g / (sqrt(nu) + eps)"),
    float_param("initial_scale", 0.0, 0.0, HUGE_VAL, 0u, "start value of the accumulator nu"),
    float_param("momentum", 0.0, 0.0, 1.0, ONSAC_PARAM_MAX_EXCLUSIVE, "momentum (0: none)"),
    bool_param("nesterov", false, "Nesterov momentum (optax; needs momentum > 0)"),
    bool_param("centered", false, "divide by the running variance instead of the second moment"),
};

std::unique_ptr<onsac::Optimizer> make(const onsac::sdk::Request& r) {
  onsac::optim::RmspropOptions o;
  o.learning_rate = r.get_float("learning_rate");
  o.decay = r.get_float("decay");
  o.eps = r.get_float("eps");
  o.eps_in_sqrt = r.get_bool("eps_in_sqrt");
  o.initial_scale = r.get_float("initial_scale");
  o.momentum = r.get_float("momentum");
  o.nesterov = r.get_bool("nesterov");
  o.centered = r.get_bool("centered");
  return std::make_unique<onsac::optim::Rmsprop>(static_cast<std::size_t>(r.count()), o);
}

}  // namespace

ONSAC_PLUGIN(onsac::Optimizer, "rmsprop", "1.0.0",
             "RMSProp, optax semantics by default (eps inside the square root), PyTorch variant",
             "eps_in_sqrt,momentum,nesterov,centered,initial_scale,elementwise", kParams, make)
