// Symbol visibility for types that cross the plugin boundary. Plugins are built with
// -fvisibility=hidden; interfaces stay visible so that their typeinfo is shared.
#pragma once

#if defined(_WIN32)
#define ONSAC_INTERFACE
#define ONSAC_EXPORT __declspec(dllexport)
#else
#define ONSAC_INTERFACE __attribute__((visibility("default")))
#define ONSAC_EXPORT __attribute__((visibility("default")))
#endif
