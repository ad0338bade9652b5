# ibatm_core: volumes, sampling, cameras, compositing, images, metrics, config.
# Sources are globbed so that adding a module is adding its files.
file(GLOB IBATM_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# OpenVDB's side of VdbField goes into modules/vdb (libibatm_vdb.so), loaded on demand.
set(IBATM_OPENVDB_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/openvdb_field.cpp ${CMAKE_CURRENT_SOURCE_DIR}/vdb_reader.cpp
  CACHE INTERNAL "core sources that need OpenVDB")
list(REMOVE_ITEM IBATM_CORE_SOURCES ${IBATM_OPENVDB_SOURCES})
add_library(ibatm_core STATIC ${IBATM_CORE_SOURCES})
add_library(ibatm::core ALIAS ibatm_core)
target_include_directories(ibatm_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ibatm_core
  PUBLIC TBB::tbb yaml-cpp Eigen3::Eigen ibatm_options
  PRIVATE OpenEXR::OpenEXR PNG::PNG ZLIB::ZLIB ${XXHASH_LIBRARY} ${CMAKE_DL_LIBS} ibatm_warnings)
target_include_directories(ibatm_core SYSTEM PUBLIC ${XXHASH_INCLUDE_DIR})
# glibc's vector math (libmvec, part of libc6 on x86-64): the fast path's powers in opacity
# correction and shading (core/lane_shading.h calls it wherever glibc and AVX2 are there).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  find_library(IBATM_MVEC_LIBRARY NAMES mvec libmvec.so.1)
  if(IBATM_MVEC_LIBRARY)
    target_link_libraries(ibatm_core PUBLIC ${IBATM_MVEC_LIBRARY})
  endif()
endif()
# Neither OpenImageIO nor OpenVDB is linked: core/oiio_on_demand.cpp and vdb_on_demand.cpp
# load modules/oiio and modules/vdb on first use.
# The build tree is the last place module_loader.cpp looks for a module, so that the
# test executables (in build/tests) find it too.
set_source_files_properties(module_loader.cpp PROPERTIES
  COMPILE_DEFINITIONS "IBATM_MODULE_BUILD_DIR=\"${IBATM_MODULE_OUTPUT_DIR}\"")
# Whatever links core may load the modules: build them first.
add_dependencies(ibatm_core ibatm_oiio_module ibatm_vdb_module)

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
set_source_files_properties(flip.cpp image_filter.cpp image_metrics.cpp ssim.cpp renderer.cpp batch_render.cpp shared_walk.cpp weight_cache.cpp
  voxel_passes.cpp cell_ranges.cpp gradient_max.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
