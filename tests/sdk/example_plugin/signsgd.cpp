// signSGD (Bernstein et al., 2018) as an onsac optimizer plugin: p <- p - lr * sign(g).
// Written only against the installed SDK headers.
#include <onsac/optimizer.hpp>
#include <onsac/plugin_sdk.hpp>

#include <cmath>
#include <cstring>
#include <memory>

namespace {

class SignSgd final : public onsac::Optimizer {
 public:
  SignSgd(std::size_t n, double lr) : n_(n), lr_(lr) {}
  std::size_t size() const noexcept override { return n_; }
  void step(float* params, const float* grads) noexcept override {
    const float lr = static_cast<float>(lr_);
    for (std::size_t i = 0; i < n_; ++i) {
      const float g = grads[i];
      params[i] -= lr * static_cast<float>((g > 0.0f) - (g < 0.0f));
    }
    ++steps_;
  }
  void reset() noexcept override { steps_ = 0; }
  double learning_rate() const noexcept override { return lr_; }
  void set_learning_rate(double lr) noexcept override { lr_ = lr; }
  std::size_t step_count() const noexcept override { return steps_; }
  std::size_t state_bytes() const noexcept override { return sizeof steps_; }
  void save_state(std::byte* out) const noexcept override {
    std::memcpy(out, &steps_, sizeof steps_);
  }
  bool load_state(const std::byte* in, std::size_t bytes) noexcept override {
    if (bytes != sizeof steps_) return false;
    std::memcpy(&steps_, in, sizeof steps_);
    return true;
  }

 private:
  std::size_t n_;
  double lr_;
  std::size_t steps_ = 0;
};

constexpr onsac_param_spec kParams[] = {
    onsac::sdk::float_param("learning_rate", 1e-3, 0.0, HUGE_VAL, ONSAC_PARAM_MIN_EXCLUSIVE,
                            "step size per coordinate"),
};

std::unique_ptr<onsac::Optimizer> make(const onsac::sdk::Request& r) {
  return std::make_unique<SignSgd>(r.count(), r.get_float("learning_rate"));
}

}  // namespace

ONSAC_PLUGIN(onsac::Optimizer, "signsgd", "1.0.0", "signSGD: step against the gradient's sign",
             "flat", kParams, make)
