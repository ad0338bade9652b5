# Test suites: one GoogleTest executable per folder, registered with ctest.
find_package(GTest 1.10 REQUIRED)
include(GoogleTest)

function(ibatm_test_suite name folder label)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(NOT srcs)
    return()
  endif()
  add_executable(${name} ${srcs})
  # The VDB code linked in (not loaded from libibatm_vdb.so): the tests write and read
  # .vdb files with OpenVDB themselves.
  target_link_libraries(${name} PRIVATE ibatm_experiments ibatm_vdb_objects GTest::gtest GTest::gtest_main
    ibatm_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    IBATM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" IBATM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

ibatm_test_suite(ibatm_unit_tests unit unit)
ibatm_test_suite(ibatm_analytic_tests analytic analytic)
ibatm_test_suite(ibatm_property_tests property property)
ibatm_test_suite(ibatm_regression_tests regression regression)
ibatm_test_suite(ibatm_stress_tests stress stress)
# The paper's claims: the head phantom, boundary contrast, flicker (tests/claims/).
ibatm_test_suite(ibatm_claims_tests claims claims)
# Bad input end to end through the binary (tests/cli/): needs ibatm built first.
ibatm_test_suite(ibatm_cli_tests cli cli)
add_dependencies(ibatm_cli_tests ibatm)
target_compile_definitions(ibatm_cli_tests PRIVATE IBATM_EXE="$<TARGET_FILE:ibatm>")
target_link_libraries(ibatm_cli_tests PRIVATE ZLIB::ZLIB)

# Run-time measure plugins (core/measure_plugin.h): the template's example measure built
# against the source tree, and two libraries the loader must refuse. The unit tests load
# them, so they export ibatm's symbols as the ibatm executable does, and the generic
# measure suites run over the example plugin's measure as well.
add_library(ibatm_example_plugin MODULE ${PROJECT_SOURCE_DIR}/experiments/plugin_template/iso_crossing.cpp)
add_library(ibatm_test_plugin_bad_abi MODULE unit/plugins/bad_abi.cpp)
add_library(ibatm_test_plugin_no_entry MODULE unit/plugins/no_entry.cpp)
set_target_properties(ibatm_example_plugin PROPERTIES OUTPUT_NAME iso_crossing)
foreach(plugin ibatm_example_plugin ibatm_test_plugin_bad_abi ibatm_test_plugin_no_entry)
  target_link_libraries(${plugin} PRIVATE ibatm_plugin_api ibatm_warnings)
  set_target_properties(${plugin} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/plugins)
  add_dependencies(ibatm_unit_tests ${plugin})
endforeach()
set_target_properties(ibatm_unit_tests PROPERTIES ENABLE_EXPORTS ON)
target_compile_definitions(ibatm_unit_tests PRIVATE IBATM_TEST_PLUGIN_DIR="${CMAKE_CURRENT_BINARY_DIR}/plugins")

# The plugin template from outside the tree: install ibatm to a temporary prefix, build
# experiments/plugin_template with find_package(ibatm), list and render its measure.
add_test(NAME install.plugin_template
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/plugin_template_test.sh ${PROJECT_BINARY_DIR}
          ${PROJECT_SOURCE_DIR}/experiments/plugin_template ${CMAKE_CURRENT_BINARY_DIR}/plugin_template_work)
set_tests_properties(install.plugin_template PROPERTIES LABELS install TIMEOUT 600)

# The independent float64 implementation of SPEC.md in numpy (tests/reference/).
find_program(IBATM_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(IBATM_SYSTEM_PYTHON AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/reference/check_against_ibatm.py)
  add_test(NAME reference.spec_numpy_axis
    COMMAND ${IBATM_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/reference/check_against_ibatm.py
            --ibatm $<TARGET_FILE:ibatm> --work ${CMAKE_CURRENT_BINARY_DIR}/reference_work)
  set_tests_properties(reference.spec_numpy_axis PROPERTIES LABELS reference TIMEOUT 900)
endif()

# The lane-sampler test compares paths bit for bit: build it as renderer.cpp is built.
set_source_files_properties(unit/dense_sampler_test.cpp unit/native_sampler_test.cpp unit/stencil_sampler_test.cpp
  unit/voxel_passes_test.cpp unit/gradient_max_test.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

# Sweeps over many processes (experiments/cluster/): shard selection, locks, sharded runs.
ibatm_test_suite(ibatm_cluster_tests slurm/unit unit)

# A real one-node Slurm on 127.0.0.1 (tests/slurm/slurm_cluster.py), started in a temporary
# folder and stopped by each test: a 4-task array against one process, and a killed task
# resubmitted. Skipped, with the reason, where the daemons cannot start.
if(IBATM_SYSTEM_PYTHON)
  # resubmit: renders of 20 steps, so that a shard's records land walk after walk.
  foreach(scenario_experiment array:sweep40 resubmit:sweep_steps)
    string(REPLACE ":" ";" pair ${scenario_experiment})
    list(GET pair 0 scenario)
    list(GET pair 1 experiment)
    add_test(NAME slurm.${scenario}
      COMMAND ${IBATM_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_test.py ${scenario}
              --ibatm $<TARGET_FILE:ibatm> --experiment ${CMAKE_CURRENT_SOURCE_DIR}/slurm/${experiment}.yaml)
    # Alone: its kill-midway scenario times a task against its records, which other tests slow.
    set_tests_properties(slurm.${scenario} PROPERTIES LABELS slurm SKIP_RETURN_CODE 77 TIMEOUT 300
                         RESOURCE_LOCK slurm_cluster RUN_SERIAL TRUE)
  endforeach()
endif()

# A tiny turntable through `ibatm run` (tests/claims/): videos, GIF previews, flicker.
if(IBATM_SYSTEM_PYTHON)
  add_test(NAME claims.turntable_tiny
    COMMAND ${IBATM_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/claims/check_turntable.py
            $<TARGET_FILE:ibatm> ${CMAKE_CURRENT_BINARY_DIR}/claims_work)
  set_tests_properties(claims.turntable_tiny PROPERTIES LABELS claims TIMEOUT 300)
endif()

# `ibatm explore`: its HTTP API (label explorer) and its page in headless Chromium
# (label browser; skipped when Chromium or Selenium is missing).
if(IBATM_SYSTEM_PYTHON)
  add_test(NAME explorer.api
    COMMAND ${IBATM_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/explorer/api_test.py $<TARGET_FILE:ibatm>)
  set_tests_properties(explorer.api PROPERTIES LABELS explorer TIMEOUT 300)
  add_test(NAME browser.explorer_page
    COMMAND ${IBATM_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/browser/explorer_browser_test.py $<TARGET_FILE:ibatm>)
  set_tests_properties(browser.explorer_page PROPERTIES LABELS browser TIMEOUT 300)
endif()

# The Python module (experiments/python/): pytest over the package assembled in
# <build>/python, one ctest per test file; the files compare with the ibatm executable.
if(IBATM_BUILD_PYTHON)
  file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
  foreach(test_file ${python_tests})
    get_filename_component(test_name ${test_file} NAME_WE)
    string(REGEX REPLACE "^test_" "" test_name ${test_name})
    add_test(NAME python.${test_name}
      COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test_file})
    set_tests_properties(python.${test_name} PROPERTIES LABELS python TIMEOUT 600
      ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;IBATM_EXE=$<TARGET_FILE:ibatm>;IBATM_SOURCE_DIR=${PROJECT_SOURCE_DIR};IBATM_BINARY_DIR=${PROJECT_BINARY_DIR};IBATM_CMAKE=${CMAKE_COMMAND};IBATM_TEST_PLUGIN_DIR=${CMAKE_CURRENT_BINARY_DIR}/plugins")
  endforeach()
  # test_plugins.py loads the plugins built above.
  add_dependencies(ibatm_python ibatm_example_plugin ibatm_test_plugin_bad_abi ibatm_test_plugin_no_entry)
endif()
