// The plugin author's side of the SDK: typed access to resolved hyperparameters and the
// ONSAC_PLUGIN macro that defines the C entry point with the ABI record.
//
//   #include <onsac/plugin_sdk.hpp>
//   constexpr onsac_param_spec kParams[] = {
//       onsac::sdk::float_param("learning_rate", 1e-3, 0.0, HUGE_VAL, ONSAC_PARAM_MIN_EXCLUSIVE,
//                               "step size"),
//   };
//   std::unique_ptr<onsac::Optimizer> make(const onsac::sdk::Request& r) { ... }
//   ONSAC_PLUGIN(onsac::Optimizer, "mysgd", "1.0.0", "plain SGD", "", kParams, make)
//
// The factory may throw; the generated create() catches everything and reports the message to the
// host, so no exception crosses the boundary.
#pragma once

#include <onsac/plugin.h>
#include <onsac/abi.hpp>
#include <onsac/visibility.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

namespace onsac::sdk {

template <class Interface>
struct kind_of;
template <>
struct kind_of<Optimizer> {
  static constexpr uint32_t value = ONSAC_PLUGIN_OPTIMIZER;
};
template <>
struct kind_of<Physics> {
  static constexpr uint32_t value = ONSAC_PLUGIN_ENVIRONMENT;
};

constexpr onsac_param_spec float_param(const char* name, double def, double lo, double hi,
                                       uint32_t flags, const char* doc) {
  return onsac_param_spec{name, ONSAC_PARAM_FLOAT, flags, def, nullptr, lo, hi, nullptr, doc};
}
constexpr onsac_param_spec int_param(const char* name, int64_t def, int64_t lo, int64_t hi,
                                     const char* doc) {
  return onsac_param_spec{name,
                          ONSAC_PARAM_INT,
                          0u,
                          static_cast<double>(def),
                          nullptr,
                          static_cast<double>(lo),
                          static_cast<double>(hi),
                          nullptr,
                          doc};
}
constexpr onsac_param_spec bool_param(const char* name, bool def, const char* doc) {
  return onsac_param_spec{name, ONSAC_PARAM_BOOL, 0u, def ? 1.0 : 0.0, nullptr, 0.0,
                          1.0,  nullptr,          doc};
}
// `choices`: allowed values separated by '|', or nullptr for any string.
constexpr onsac_param_spec string_param(const char* name, const char* def, const char* choices,
                                        const char* doc) {
  return onsac_param_spec{name, ONSAC_PARAM_STRING, 0u, 0.0, def, 0.0, 0.0, choices, doc};
}

// Read-only view of what the host asks for, with typed lookup of the resolved parameters. The host
// has already checked names, types and ranges against the plugin's spec, so a failed lookup here is
// a bug in the plugin and throws std::logic_error.
class Request {
 public:
  explicit Request(const onsac_create_request& r) : r_(r) {}
  uint64_t count() const { return r_.count; }
  const char* path() const { return r_.path; }
  double get_float(std::string_view name) const { return find(name, ONSAC_PARAM_FLOAT).number; }
  int64_t get_int(std::string_view name) const { return find(name, ONSAC_PARAM_INT).integer; }
  bool get_bool(std::string_view name) const { return find(name, ONSAC_PARAM_BOOL).number != 0.0; }
  std::string get_string(std::string_view name) const {
    const char* s = find(name, ONSAC_PARAM_STRING).string;
    return s ? std::string(s) : std::string();
  }

 private:
  const onsac_param_value& find(std::string_view name, uint32_t type) const {
    for (size_t i = 0; i < r_.param_count; ++i) {
      const onsac_param_value& v = r_.params[i];
      if (v.name && name == v.name) {
        if (v.type != type)
          throw std::logic_error("parameter '" + std::string(name) + "' has another type");
        return v;
      }
    }
    throw std::logic_error("no parameter '" + std::string(name) + "' in the request");
  }
  const onsac_create_request& r_;
};

namespace detail {

inline void write_error(char* error, size_t capacity, const char* what) noexcept {
  if (!error || capacity == 0) return;
  std::strncpy(error, what ? what : "unknown error", capacity - 1);
  error[capacity - 1] = '\0';
}

template <class Interface, auto Factory>
void* create(const onsac_create_request* request, char* error, size_t capacity) noexcept {
  try {
    std::unique_ptr<Interface> object = Factory(Request(*request));
    if (!object) {
      write_error(error, capacity, "the factory returned no object");
      return nullptr;
    }
    return object.release();
  } catch (const std::exception& e) {
    write_error(error, capacity, e.what());
  } catch (...) {
    write_error(error, capacity, "unknown exception");
  }
  return nullptr;
}

template <class Interface>
void destroy(void* object) noexcept {
  delete static_cast<Interface*>(object);
}

template <class Interface, auto Factory>
onsac_plugin_info make_info(const char* name, const char* version, const char* description,
                            const char* capabilities, const onsac_param_spec* params, size_t n,
                            const void* (*extension)(const char*) = nullptr) {
  onsac_plugin_info info{};
  info.abi_version = ONSAC_PLUGIN_ABI_VERSION;
  info.info_size = static_cast<uint32_t>(sizeof(onsac_plugin_info));
  info.kind = kind_of<Interface>::value;
  info.name = name;
  info.version = version;
  info.compiler = ONSAC_COMPILER_ID;
  info.description = description;
  info.capabilities = capabilities;
  const auto l = abi::layouts();
  for (int i = 0; i < ONSAC_LAYOUT_COUNT; ++i) info.layouts[i] = l[static_cast<size_t>(i)];
  info.params = params;
  info.param_count = n;
  info.create = &create<Interface, Factory>;
  info.destroy = &destroy<Interface>;
  info.extension = extension;
  return info;
}

template <class Interface, auto Factory, size_t N>
onsac_plugin_info make_info(const char* name, const char* version, const char* description,
                            const char* capabilities, const onsac_param_spec (&params)[N],
                            const void* (*extension)(const char*) = nullptr) {
  return make_info<Interface, Factory>(name, version, description, capabilities, params, N,
                                       extension);
}

}  // namespace detail
}  // namespace onsac::sdk

// Defines the plugin's C entry point. PARAMS is an array of onsac_param_spec (use
// ONSAC_NO_PARAMS for none); FACTORY is `std::unique_ptr<INTERFACE> f(const onsac::sdk::Request&)`.
#define ONSAC_PLUGIN(INTERFACE, NAME, VERSION, DESCRIPTION, CAPABILITIES, PARAMS, FACTORY)     \
  extern "C" ONSAC_EXPORT const onsac_plugin_info* onsac_plugin_entry(void) {                  \
    static const onsac_plugin_info info = ::onsac::sdk::detail::make_info<INTERFACE, FACTORY>( \
        NAME, VERSION, DESCRIPTION, CAPABILITIES, PARAMS);                                     \
    return &info;                                                                              \
  }

// As ONSAC_PLUGIN, with optional extensions (see <onsac/extensions.h>): EXTENSION is
// `const void* f(const char* name)` returning the extension's function pointer or nullptr.
#define ONSAC_PLUGIN_WITH_EXTENSIONS(INTERFACE, NAME, VERSION, DESCRIPTION, CAPABILITIES, PARAMS, \
                                     FACTORY, EXTENSION)                                          \
  extern "C" ONSAC_EXPORT const onsac_plugin_info* onsac_plugin_entry(void) {                     \
    static const onsac_plugin_info info = ::onsac::sdk::detail::make_info<INTERFACE, FACTORY>(    \
        NAME, VERSION, DESCRIPTION, CAPABILITIES, PARAMS, EXTENSION);                             \
    return &info;                                                                                 \
  }

#define ONSAC_PLUGIN_NO_PARAMS(INTERFACE, NAME, VERSION, DESCRIPTION, CAPABILITIES, FACTORY)     \
  extern "C" ONSAC_EXPORT const onsac_plugin_info* onsac_plugin_entry(void) {                    \
    static const onsac_plugin_info info = ::onsac::sdk::detail::make_info<INTERFACE, FACTORY>(   \
        NAME, VERSION, DESCRIPTION, CAPABILITIES, static_cast<const onsac_param_spec*>(nullptr), \
        0);                                                                                      \
    return &info;                                                                                \
  }
