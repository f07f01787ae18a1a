// Config structs shared by the tests: one of each supported member type.
#pragma once

#include <onsac/config/binding.hpp>
#include <onsac/config/checks.hpp>

#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace onsac::config::test {

namespace cfg = onsac::config;

// The example of the binding convention.
struct HopperParams {
  double forward_reward_weight = 1.0;
  std::array<double, 2> healthy_z_range = {0.7, std::numeric_limits<double>::infinity()};
  int frame_skip = 4;
  bool terminate_when_unhealthy = true;
  std::string xml_file;  // empty = built-in

  template <class V>
  void visit(V& v) {
    v("forward_reward_weight", forward_reward_weight, "weight of the forward reward");
    v("healthy_z_range", healthy_z_range, "healthy torso height (open interval)");
    v("frame_skip", frame_skip, "physics substeps per env step", cfg::at_least(1));
    v("terminate_when_unhealthy", terminate_when_unhealthy, "end the episode when unhealthy");
    v("xml_file", xml_file, "model file; empty for the project's own");
  }
  bool operator==(const HopperParams&) const = default;
};

struct Layer {
  int width = 256;
  std::string activation = "tanh";
  template <class V>
  void visit(V& v) {
    v("width", width, "units", cfg::positive());
    v("activation", activation, "nonlinearity", cfg::one_of({"tanh", "relu", "elu"}));
  }
  bool operator==(const Layer&) const = default;
};

// Every member kind, with checks.
struct Everything {
  bool flag = false;
  int count = 3;
  std::int64_t big = 0;
  std::uint64_t seed = 0;
  double rate = 0.5;
  float scale = 1.0f;
  std::string name = "x";
  std::array<int, 3> dims = {1, 2, 3};
  std::vector<double> weights;
  std::vector<int> sizes;
  std::vector<std::string> tags;
  std::optional<double> clip;
  std::optional<std::string> note;
  Layer layer;
  std::map<std::string, Layer> heads;
  double gamma = 0.99;     // [0, 1)
  double tau = 0.005;      // (0, 1]
  double temperature = 1;  // > 0
  std::array<double, 2> window = {0.0, 1.0};

  template <class V>
  void visit(V& v) {
    v("flag", flag, "a boolean");
    v("count", count, "an int in [0, 10]", cfg::range(0, 10));
    v("big", big, "an int64");
    v("seed", seed, "a uint64");
    v("rate", rate, "in [0, 1]", cfg::unit_interval());
    v("scale", scale, "a float");
    v("name", name, "a string");
    v("dims", dims, "three ints, each >= 1", cfg::at_least(1));
    v("weights", weights, "non-negative weights", cfg::non_negative());
    v("sizes", sizes, "sizes");
    v("tags", tags, "tags");
    v("clip", clip, "optional clip", cfg::positive());
    v("note", note, "optional note");
    v("layer", layer, "a nested table");
    v("heads", heads, "a table of layers");
    v("gamma", gamma, "discount", cfg::range(0.0, 1.0, cfg::Interval::right_open));
    v("tau", tau, "target smoothing", cfg::range(0.0, 1.0, cfg::Interval::left_open));
    v("temperature", temperature, "initial temperature", cfg::greater_than(0.0));
    v("window", window, "an ordered pair",
      cfg::satisfies([](const std::array<double, 2>& w) { return w[0] < w[1]; },
                     "the first element must be below the second"));
  }
  bool operator==(const Everything&) const = default;
};

// Cross-field validation.
struct Schedule {
  int start = 0;
  int stop = 10;
  template <class V>
  void visit(V& v) {
    v("start", start, "first step");
    v("stop", stop, "last step");
  }
  void validate(cfg::Validator& v) const {
    if (stop <= start)
      v.error_at("stop", "must be greater than start (" + std::to_string(start) + ")");
  }
};

}  // namespace onsac::config::test
