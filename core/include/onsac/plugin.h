/* onsac plugin ABI: the one C-linkage entry every plugin exports.
 *
 * The host dlopen()s a candidate file, looks up ONSAC_PLUGIN_ENTRY_SYMBOL and calls it. The entry
 * returns a pointer to a static, immutable onsac_plugin_info. The host reads `abi_version` and
 * `info_size` first (these two fields never move), then checks the compiler identity and the
 * size/alignment of every structure the two sides exchange (`layouts`). Only when all of them match
 * does the host call `create`, the first moment a C++ object crosses the boundary.
 *
 * Plugin authors do not fill this by hand: include <onsac/plugin_sdk.hpp> and use
 * ONSAC_PLUGIN (or ONSAC_PLUGIN_WITH_EXTENSIONS). This header is plain C so that the handshake itself depends on nothing but
 * the C ABI.
 */
#ifndef ONSAC_PLUGIN_H_
#define ONSAC_PLUGIN_H_

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Bump on any change to a structure or interface that crosses the boundary. */
#define ONSAC_PLUGIN_ABI_VERSION 2u
#define ONSAC_PLUGIN_ENTRY_SYMBOL "onsac_plugin_entry"

typedef enum onsac_plugin_kind {
  ONSAC_PLUGIN_ENVIRONMENT = 1, /* a physics engine: implements onsac::Physics   */
  ONSAC_PLUGIN_OPTIMIZER = 2    /* a first-order optimizer: onsac::Optimizer      */
} onsac_plugin_kind;

typedef enum onsac_param_type {
  ONSAC_PARAM_FLOAT = 1, /* double; a TOML integer is accepted too                */
  ONSAC_PARAM_INT = 2,   /* int64                                                  */
  ONSAC_PARAM_BOOL = 3,
  ONSAC_PARAM_STRING = 4 /* optionally restricted to `choices`                     */
} onsac_param_type;

/* Flags of onsac_param_spec. */
#define ONSAC_PARAM_MIN_EXCLUSIVE 1u /* value > min_value instead of >=          */
#define ONSAC_PARAM_MAX_EXCLUSIVE 2u /* value < max_value instead of <=          */

/* One hyperparameter a plugin accepts. The host validates the TOML table of the plugin against the
 * plugin's list (unknown keys, types, ranges, choices) and fills in defaults, so every plugin gets
 * the same strict checking and the same error messages. */
typedef struct onsac_param_spec {
  const char* name;           /* TOML key, e.g. "learning_rate"                             */
  uint32_t type;              /* onsac_param_type                                           */
  uint32_t flags;             /* ONSAC_PARAM_MIN_EXCLUSIVE | ONSAC_PARAM_MAX_EXCLUSIVE      */
  double default_number;      /* default of FLOAT / INT / BOOL (0 or 1)                     */
  const char* default_string; /* default of STRING                                          */
  double min_value;           /* bounds of FLOAT / INT (use -/+HUGE_VAL for none)          */
  double max_value;
  const char* choices; /* STRING: allowed values separated by '|', or NULL for any   */
  const char* doc;     /* one line, shown by `onsac plugins --verbose`               */
} onsac_param_spec;

/* One resolved value, in the order of the plugin's spec list; every spec has exactly one value. */
typedef struct onsac_param_value {
  const char* name;
  uint32_t type;
  double number;      /* FLOAT, and BOOL as 0/1                                            */
  int64_t integer;    /* INT                                                               */
  const char* string; /* STRING (owned by the host, valid during create())                 */
} onsac_param_value;

/* What the host asks a plugin to build. */
typedef struct onsac_create_request {
  const onsac_param_value* params; /* resolved hyperparameters, spec order          */
  size_t param_count;
  uint64_t count;   /* optimizer: number of float parameters it updates  */
  const char* path; /* environment: model file to load (UTF-8), or NULL  */
} onsac_create_request;

typedef struct onsac_layout {
  uint32_t size;
  uint32_t align;
} onsac_layout;

/* Index into onsac_plugin_info::layouts; names for messages in onsac_layout_names(). */
typedef enum onsac_layout_id {
  ONSAC_LAYOUT_PLUGIN_INFO = 0,
  ONSAC_LAYOUT_PARAM_SPEC,
  ONSAC_LAYOUT_PARAM_VALUE,
  ONSAC_LAYOUT_CREATE_REQUEST,
  ONSAC_LAYOUT_OPTIMIZER,  /* onsac::Optimizer (vtable probe)               */
  ONSAC_LAYOUT_PHYSICS,    /* onsac::Physics (vtable probe)                 */
  ONSAC_LAYOUT_BODY_STATE, /* onsac::BodyState                            */
  ONSAC_LAYOUT_MODEL_INFO, /* onsac::ModelInfo                            */
  ONSAC_LAYOUT_RAW_TRACE,  /* onsac_raw_trace (extensions.h)               */
  ONSAC_LAYOUT_RAW_RESULT, /* onsac_raw_result (extensions.h)              */
  ONSAC_LAYOUT_PHYSICS_SCALES, /* onsac::PhysicsScales                     */
  ONSAC_LAYOUT_COUNT
} onsac_layout_id;

typedef struct onsac_plugin_info {
  uint32_t abi_version; /* ONSAC_PLUGIN_ABI_VERSION the plugin was built with; never moves */
  uint32_t info_size;   /* sizeof(onsac_plugin_info) as the plugin sees it; never moves    */
  uint32_t kind;        /* onsac_plugin_kind                                              */
  uint32_t reserved;
  const char* name;         /* e.g. "adam", "mujoco"                                 */
  const char* version;      /* the plugin's own version, e.g. "1.0.0"               */
  const char* compiler;     /* ONSAC_COMPILER_ID of the plugin's build               */
  const char* description;  /* one line                                              */
  const char* capabilities; /* comma-separated names, e.g. "contact_forces,sites"    */
  onsac_layout layouts[ONSAC_LAYOUT_COUNT];
  const onsac_param_spec* params;
  size_t param_count;
  /* Builds the object (an onsac::Optimizer* or onsac::Physics*, returned as void*). On failure
   * returns NULL and writes a message (NUL-terminated, at most error_capacity bytes). Never throws.
   */
  void* (*create)(const onsac_create_request* request, char* error, size_t error_capacity);
  /* Destroys an object made by create(). Runs the plugin's own destructor and operator delete. */
  void (*destroy)(void* object);
  /* Optional named extensions (see extensions.h): the function pointer of the extension `name`,
   * or NULL when the plugin does not provide it. May itself be NULL (no extensions). */
  const void* (*extension)(const char* name);
} onsac_plugin_info;

typedef const onsac_plugin_info* (*onsac_plugin_entry_fn)(void);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* ONSAC_PLUGIN_H_ */
