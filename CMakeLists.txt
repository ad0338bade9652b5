# ibatm: Importance-Based Accumulated Transparency Modulation (Wan & Hansen 2010).
# Top level: options, dependencies, subfolders. No sources here.
cmake_minimum_required(VERSION 3.22)
project(ibatm VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(IBATM_BUILD_TESTS "Build the GoogleTest suites" ON)
option(IBATM_BUILD_BENCHMARKS "Build the Google Benchmark programs" OFF)
option(IBATM_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(IBATM_ENABLE_DCHECKS "Keep IBATM_DCHECK assertions in release builds" OFF)
option(IBATM_NATIVE "Compile for the building machine's CPU (-march=native)" ON)
set(IBATM_SANITIZE "" CACHE STRING "Sanitizers: empty, address, undefined, address;undefined, thread")
option(IBATM_BUILD_FUZZERS "Build the libFuzzer targets in tests/fuzz (needs clang; implies ASan+UBSan)" OFF)

# --- dependencies (Debian bookworm packages; see scripts/setup.sh) -------------------
# What each library is for and when it is loaded: README.md, "Libraries". The ibatm
# executable links only what every command may need; OpenImageIO (whose package pulls in
# some 260 shared libraries) and OpenVDB live in modules/ and are dlopen()ed on first use.
# Debian ships FindOpenVDB.cmake outside CMake's default module path.
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB /usr/lib/cmake/OpenVDB)
find_package(OpenVDB 10 REQUIRED)
find_package(TBB REQUIRED)
find_package(OpenEXR 3 CONFIG REQUIRED)
find_package(PNG 1.6 REQUIRED)
find_package(OpenImageIO 2.4 CONFIG REQUIRED)
# Debian's OpenImageIO target names /usr/include/opencv4, which need not exist.
foreach(prop INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
  get_target_property(dirs OpenImageIO::OpenImageIO ${prop})
  if(dirs)
    list(FILTER dirs EXCLUDE REGEX "opencv4")
    set_target_properties(OpenImageIO::OpenImageIO PROPERTIES ${prop} "${dirs}")
  endif()
endforeach()
find_package(yaml-cpp 0.7 CONFIG REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(ZLIB REQUIRED)
# XXH3 digests of volume files (core/checksum.cpp): Debian ships no CMake package for it.
find_path(XXHASH_INCLUDE_DIR xxhash.h REQUIRED)
find_library(XXHASH_LIBRARY xxhash REQUIRED)
# The Python module (experiments/python/) over Debian's pybind11 and /usr/bin/python3,
# not the first python3 on a PATH (which may be another installation without numpy).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG QUIET)
# Off by default in sanitizer and fuzzer builds: an extension module needs the sanitizer
# runtime preloaded into the interpreter.
set(IBATM_PYTHON_DEFAULT ${pybind11_FOUND})
if(IBATM_SANITIZE OR IBATM_BUILD_FUZZERS)
  set(IBATM_PYTHON_DEFAULT OFF)
endif()
option(IBATM_BUILD_PYTHON "Build the Python module `import ibatm` (needs pybind11)" ${IBATM_PYTHON_DEFAULT})
if(IBATM_BUILD_PYTHON AND NOT pybind11_FOUND)
  message(FATAL_ERROR "IBATM_BUILD_PYTHON needs pybind11 (Debian: pybind11-dev python3-dev)")
endif()

# --- flags as interface targets --------------------------------------------------------
add_library(ibatm_warnings INTERFACE)
target_compile_options(ibatm_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  $<$<BOOL:${IBATM_WARNINGS_AS_ERRORS}>:-Werror>
  # GCC 12 reports std::string concatenation as overlapping memcpy (GCC bug 105329).
  $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-restrict>
  # GCC 12's own AVX-512 headers start vectors as _mm512_undefined_*() and then warn
  # that they are (or may be) used uninitialised (GCC bug 105593, fixed in 13).
  $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-maybe-uninitialized>
  $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-uninitialized>)

add_library(ibatm_options INTERFACE)
if(IBATM_NATIVE)
  target_compile_options(ibatm_options INTERFACE -march=native)
endif()
# -fopenmp-simd honours `#pragma omp simd` on the kernel's sample loops without
# linking an OpenMP runtime (threads come from TBB).
target_compile_options(ibatm_options INTERFACE -fno-math-errno -fopenmp-simd)
if(IBATM_BUILD_PYTHON)
  # The module links the static libraries into a shared object: position-independent code,
  # and no semantic interposition so that the libraries inline their own functions as the
  # executable's position-independent build does.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  target_compile_options(ibatm_options INTERFACE -fno-semantic-interposition)
endif()
if(IBATM_ENABLE_DCHECKS)
  target_compile_definitions(ibatm_options INTERFACE IBATM_ENABLE_DCHECKS=1)
endif()
if(IBATM_SANITIZE)
  string(REPLACE ";" "," san "${IBATM_SANITIZE}")
  target_compile_options(ibatm_options INTERFACE -fsanitize=${san} -fno-omit-frame-pointer
    -fno-sanitize-recover=all)
  target_link_options(ibatm_options INTERFACE -fsanitize=${san})
endif()
if(IBATM_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "IBATM_BUILD_FUZZERS needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage feedback for libFuzzer in every library, plus the sanitizers that turn
  # silent memory errors and undefined behaviour into findings.
  target_compile_options(ibatm_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined
    -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(ibatm_options INTERFACE -fsanitize=address,undefined)
endif()

# ibatm's modules (modules/) land beside build/ibatm, where core/module_loader.h looks.
set(IBATM_MODULE_OUTPUT_DIR ${PROJECT_BINARY_DIR})
add_subdirectory(core)
add_subdirectory(modules)
add_subdirectory(measures)
add_subdirectory(experiments)
if(IBATM_BUILD_PYTHON)
  add_subdirectory(experiments/python)
endif()

# --- the installed package: `find_package(ibatm)` for measure plugins --------------------
# ibatm exports its symbols so that plugins (core/plugin_api.h) link against the running
# executable instead of a second copy of ibatm; the package holds the executable, the
# headers of core/ and measures/, and ibatm::plugin_api (measures/README.md).
set_target_properties(ibatm PROPERTIES ENABLE_EXPORTS ON)
include(CMakePackageConfigHelpers)
install(TARGETS ibatm ibatm_plugin_api EXPORT ibatmTargets RUNTIME DESTINATION bin)
install(TARGETS ibatm_oiio_module ibatm_vdb_module LIBRARY DESTINATION lib/ibatm)  # core/module_loader.h looks there
install(DIRECTORY core measures DESTINATION include/ibatm FILES_MATCHING PATTERN "*.h")
install(EXPORT ibatmTargets NAMESPACE ibatm:: DESTINATION lib/cmake/ibatm)
configure_package_config_file(core/cmake/ibatmConfig.cmake.in ${PROJECT_BINARY_DIR}/ibatmConfig.cmake
  INSTALL_DESTINATION lib/cmake/ibatm)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/ibatmConfigVersion.cmake COMPATIBILITY ExactVersion)
install(FILES ${PROJECT_BINARY_DIR}/ibatmConfig.cmake ${PROJECT_BINARY_DIR}/ibatmConfigVersion.cmake
  DESTINATION lib/cmake/ibatm)

if(IBATM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(IBATM_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
