// The `adam` optimizer plugin: hyperparameter specs and factory (the class is in adam.hpp).
#include "adam.hpp"

#include <onsac/plugin_sdk.hpp>

#include <cmath>
#include <memory>

namespace {

using onsac::sdk::bool_param;
using onsac::sdk::float_param;

constexpr onsac_param_spec kParams[] = {
    float_param("learning_rate", 1e-3, 0.0, HUGE_VAL, ONSAC_PARAM_MIN_EXCLUSIVE, "step size"),
    float_param("b1", 0.9, 0.0, 1.0, ONSAC_PARAM_MAX_EXCLUSIVE, "decay of the first moment"),
    float_param("b2", 0.999, 0.0, 1.0, ONSAC_PARAM_MAX_EXCLUSIVE, "decay of the second moment"),
    float_param("eps", 1e-8, 0.0, HUGE_VAL, ONSAC_PARAM_MIN_EXCLUSIVE,
                "added to the denominator, outside the square root"),
    float_param("eps_root", 0.0, 0.0, HUGE_VAL, 0u,
                "added to the second moment inside the square root (optax)"),
    bool_param("bias_correction", true, "divide the moments by 1 - b^t"),
    float_param("weight_decay", 0.0, 0.0, HUGE_VAL, 0u,
                "decoupled weight decay (AdamW): p -= lr * weight_decay * p"),
};

std::unique_ptr<onsac::Optimizer> make(const onsac::sdk::Request& r) {
  onsac::optim::AdamOptions o;
  o.learning_rate = r.get_float("learning_rate");
  o.b1 = r.get_float("b1");
  o.b2 = r.get_float("b2");
  o.eps = r.get_float("eps");
  o.eps_root = r.get_float("eps_root");
  o.bias_correction = r.get_bool("bias_correction");
  o.weight_decay = r.get_float("weight_decay");
  return std::make_unique<onsac::optim::Adam>(static_cast<std::size_t>(r.count()), o);
}

}  // namespace

ONSAC_PLUGIN(onsac::Optimizer, "adam", "1.0.0",
             "Adam / AdamW (decoupled weight decay), optax semantics",
             "bias_correction,eps_root,decoupled_weight_decay,elementwise", kParams, make)
