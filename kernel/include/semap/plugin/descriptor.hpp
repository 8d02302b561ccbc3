#pragma once
/// @file The plain descriptor every plugin exports, and the macro that
/// writes it. See docs/abi-policy.md for what may change under which ABI number.

#include <cstdint>
#include <type_traits>

#include <boost/config.hpp>

#include "semap/core/version.hpp"
#include "semap/plugin/plugin.hpp"

/// Bumped whenever the descriptor layout or any category interface changes
/// incompatibly. The loader refuses plugins with any other number. 2
/// (2026-12-25): InferenceResult::logEvidenceProbability.
#define SEMAP_PLUGIN_ABI_VERSION 2

#define SEMAP_PLUGIN_STR2(x) #x
#define SEMAP_PLUGIN_STR(x) SEMAP_PLUGIN_STR2(x)
#define SEMAP_PLUGIN_CAT2(a, b) a##b
#define SEMAP_PLUGIN_CAT(a, b) SEMAP_PLUGIN_CAT2(a, b)

/// The exported symbol's name carries the ABI number: a plugin of another ABI
/// simply has no symbol of this name, and the loader then looks for other
/// numbers to say which ABI the plugin was built for.
#define SEMAP_PLUGIN_SYMBOL SEMAP_PLUGIN_CAT(semap_plugin_descriptor_v, SEMAP_PLUGIN_ABI_VERSION)
#define SEMAP_PLUGIN_SYMBOL_NAME "semap_plugin_descriptor_v" SEMAP_PLUGIN_STR(SEMAP_PLUGIN_ABI_VERSION)
#define SEMAP_PLUGIN_SYMBOL_PREFIX "semap_plugin_descriptor_v"

#if defined(_GLIBCXX_USE_CXX11_ABI)
#define SEMAP_CXX_ABI_TAG "libstdc++-cxx11-abi=" SEMAP_PLUGIN_STR(_GLIBCXX_USE_CXX11_ABI)
#elif defined(_LIBCPP_VERSION)
#define SEMAP_CXX_ABI_TAG "libc++-" SEMAP_PLUGIN_STR(_LIBCPP_VERSION)
#else
#define SEMAP_CXX_ABI_TAG "unknown"
#endif

#if defined(__clang__)
#define SEMAP_COMPILER_TAG "clang-" SEMAP_PLUGIN_STR(__clang_major__)
#elif defined(__GNUC__)
#define SEMAP_COMPILER_TAG "gcc-" SEMAP_PLUGIN_STR(__GNUC__)
#else
#define SEMAP_COMPILER_TAG "unknown"
#endif

extern "C" {
/// Plain data only: the loader reads every field before calling create().
/// Never reorder; append fields only under a new ABI number.
struct semap_plugin_descriptor {
  uint32_t abi_version;       ///< SEMAP_PLUGIN_ABI_VERSION when built
  uint32_t descriptor_size;   ///< sizeof(semap_plugin_descriptor) when built
  uint32_t descriptor_align;  ///< alignof(semap_plugin_descriptor) when built
  const char* name;           ///< e.g. "sarsop"
  const char* category;       ///< "solver", "inference" or "partitioner"
  const char* version;        ///< the plugin's own version
  const char* summary;        ///< one line for `semap plugins`
  const char* compiler;       ///< SEMAP_COMPILER_TAG when built
  const char* cxx_abi;        ///< SEMAP_CXX_ABI_TAG when built
  const char* kernel_version; ///< SEMAP_VERSION_STRING of the SDK it was built against
  semap::Plugin* (*create)();
  void (*destroy)(semap::Plugin*);
};
}

/// Declares `Class` (default-constructible, derived from a category
/// interface) as this library's plugin. Use once per plugin library, at
/// namespace scope:
///   SEMAP_EXPORT_PLUGIN(MySolver, "mysolver", "solver", "1.0", "What it does")
#define SEMAP_EXPORT_PLUGIN(Class, NAME, CATEGORY, VERSION, SUMMARY)                          \
  static_assert(std::is_base_of<semap::Plugin, Class>::value,                                \
                "SEMAP_EXPORT_PLUGIN: " #Class " must derive from a semap plugin interface");  \
  namespace {                                                                                \
  semap::Plugin* semap_plugin_create_() { return new Class(); }                              \
  void semap_plugin_destroy_(semap::Plugin* p) { delete p; }                                 \
  }                                                                                          \
  extern "C" BOOST_SYMBOL_EXPORT const semap_plugin_descriptor SEMAP_PLUGIN_SYMBOL;          \
  extern "C" BOOST_SYMBOL_EXPORT const semap_plugin_descriptor SEMAP_PLUGIN_SYMBOL = {       \
      SEMAP_PLUGIN_ABI_VERSION,                                                              \
      static_cast<uint32_t>(sizeof(semap_plugin_descriptor)),                                \
      static_cast<uint32_t>(alignof(semap_plugin_descriptor)),                               \
      NAME,                                                                                  \
      CATEGORY,                                                                              \
      VERSION,                                                                               \
      SUMMARY,                                                                               \
      SEMAP_COMPILER_TAG,                                                                    \
      SEMAP_CXX_ABI_TAG,                                                                     \
      SEMAP_VERSION_STRING,                                                                  \
      &semap_plugin_create_,                                                                 \
      &semap_plugin_destroy_}
