// The `sgd` optimizer plugin: hyperparameter specs and factory (the class is in sgd.hpp).
#include "sgd.hpp"

#include <onsac/plugin_sdk.hpp>

#include <cmath>
#include <memory>

namespace {

using onsac::sdk::bool_param;
using onsac::sdk::float_param;

constexpr onsac_param_spec kParams[] = {
    float_param("learning_rate", 1e-3, 0.0, HUGE_VAL, ONSAC_PARAM_MIN_EXCLUSIVE, "step size"),
    float_param("momentum", 0.0, 0.0, 1.0, ONSAC_PARAM_MAX_EXCLUSIVE,
                "momentum factor (0: plain SGD)"),
    bool_param("nesterov", false, "Nesterov momentum (needs momentum > 0, dampening = 0)"),
    float_param("dampening", 0.0, 0.0, 1.0, 0u, "dampening of the gradient in the momentum buffer"),
};

std::unique_ptr<onsac::Optimizer> make(const onsac::sdk::Request& r) {
  onsac::optim::SgdOptions o;
  o.learning_rate = r.get_float("learning_rate");
  o.momentum = r.get_float("momentum");
  o.nesterov = r.get_bool("nesterov");
  o.dampening = r.get_float("dampening");
  return std::make_unique<onsac::optim::Sgd>(static_cast<std::size_t>(r.count()), o);
}

}  // namespace

ONSAC_PLUGIN(onsac::Optimizer, "sgd", "1.0.0",
             "SGD with optional (Nesterov) momentum, PyTorch semantics",
             "momentum,nesterov,dampening,elementwise", kParams, make)
