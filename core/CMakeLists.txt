# ibatm_core: volumes, sampling, cameras, compositing, images, metrics, config.
# Sources are globbed so that adding a module is adding its files.
file(GLOB IBATM_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(ibatm_core STATIC ${IBATM_CORE_SOURCES})
add_library(ibatm::core ALIAS ibatm_core)
target_include_directories(ibatm_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ibatm_core
  PUBLIC OpenVDB::openvdb TBB::tbb OpenImageIO::OpenImageIO yaml-cpp Eigen3::Eigen ibatm_options
  PRIVATE ZLIB::ZLIB ${XXHASH_LIBRARY} ${CMAKE_DL_LIBS} ibatm_warnings)
target_include_directories(ibatm_core SYSTEM PUBLIC ${XXHASH_INCLUDE_DIR})

# What a run-time measure plugin compiles against (core/plugin_api.h): the headers and
# C++20, no library. The plugin's calls into ibatm bind to the symbols that the ibatm
# executable exports (ENABLE_EXPORTS), so the plugin and ibatm share one copy of the
# registry and ParamDict code. Installed and exported as ibatm::plugin_api.
add_library(ibatm_plugin_api INTERFACE)
add_library(ibatm::plugin_api ALIAS ibatm_plugin_api)
set_target_properties(ibatm_plugin_api PROPERTIES EXPORT_NAME plugin_api)  # ibatm::plugin_api when installed
target_include_directories(ibatm_plugin_api INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/ibatm>)
target_compile_features(ibatm_plugin_api INTERFACE cxx_std_20)
target_link_libraries(ibatm_plugin_api INTERFACE yaml-cpp)
# A plugin's lane path (core/lane_deltas.h's loops) vectorises by `#pragma omp simd` and
# must give its per-sample step's bits: no FMA contraction, as for the built-ins.
target_compile_options(ibatm_plugin_api INTERFACE -fopenmp-simd -ffp-contract=off)

# Fused multiply-adds would make a metric's rounding depend on whether the vectoriser
# computes a pixel in a loop's vector body or its scalar remainder, i.e. on buffer
# alignment; metrics must give the same bits on every run (STYLE.md §9).
# The same holds for the render kernel, whose invariants (all weights 0 = the dvr bits,
# MIDA at γ = −1 = dvr) compare different code paths bit for bit.
# The voxel passes must give the bits of SPEC §2's per-voxel formula whichever of their
# loops the vectoriser takes, and their intrinsics never contract.
set_source_files_properties(flip.cpp image_filter.cpp image_metrics.cpp ssim.cpp renderer.cpp
  voxel_passes.cpp cell_ranges.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
