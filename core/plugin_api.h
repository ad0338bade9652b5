/// @file plugin_api.h
/// @brief What a run-time measure plugin exports: an ABI version and one C entry point.
///
/// A plugin is a shared library built against the installed ibatm headers
/// (`find_package(ibatm)`, `ibatm_add_measure_plugin`). It exports two C symbols, so the
/// loader can find them with dlsym and check the version before calling any C++:
///
///   const int ibatm_measure_abi_version;              // = kMeasurePluginAbi at build time
///   int ibatm_register_measures(ibatm::MeasureRegistry*, int abiVersion);   // 0 = success
///
/// The measures it registers are ordinary SampleMeasure types, so they get the same
/// segment-wise fast path as the built-ins: one virtual call per segment of up to 64
/// samples, the per-sample `step` inlined into the plugin's own loop.
///
/// The plugin links no ibatm library: the `ibatm` executable exports its symbols
/// (ENABLE_EXPORTS), and the plugin's references to ibatm functions (the registry,
/// ParamDict, loadVolume) bind to them when it is loaded.
///
/// @code
/// #include "core/plugin_api.h"
/// struct MyMeasure : ibatm::SampleMeasure<MyMeasure> { ... };
/// IBATM_MEASURE_PLUGIN(registry) { registry.add<MyMeasure>(); }
/// @endcode
#pragma once

#include "core/measure_registry.h"
#include "core/param_dict.h"

#include <cstdio>
#include <exception>

namespace ibatm {

/// Bump whenever Measure, SegmentT, MeasureStateT, SkipSpan, LaneSegments, MeasureInfo,
/// MeasureRegistry or ParamDict change layout or meaning: a plugin built against another
/// value is refused.
constexpr int kMeasurePluginAbi = 3;  // 2: Measure gained the lane path; 3: LaneSegments positions

}  // namespace ibatm

/// Defines the plugin's two exported symbols around a function body that receives
/// `ibatm::MeasureRegistry& REGISTRY`. An exception from the body is printed and
/// reported as failure (it must not cross the C boundary).
#define IBATM_MEASURE_PLUGIN(REGISTRY)                                                          \
    static void ibatmRegisterPluginMeasures(ibatm::MeasureRegistry& REGISTRY);                 \
    extern "C" __attribute__((visibility("default"))) const int ibatm_measure_abi_version =    \
        ibatm::kMeasurePluginAbi;                                                              \
    extern "C" __attribute__((visibility("default"))) int ibatm_register_measures(             \
        ibatm::MeasureRegistry* registry, int abiVersion)                                      \
    {                                                                                          \
        if (abiVersion != ibatm::kMeasurePluginAbi || registry == nullptr) return 2;           \
        try {                                                                                  \
            ibatmRegisterPluginMeasures(*registry);                                            \
            return 0;                                                                          \
        } catch (const std::exception& e) {                                                    \
            std::fprintf(stderr, "ibatm plugin: %s\n", e.what());                              \
            return 1;                                                                          \
        }                                                                                      \
    }                                                                                          \
    static void ibatmRegisterPluginMeasures(ibatm::MeasureRegistry& REGISTRY)
