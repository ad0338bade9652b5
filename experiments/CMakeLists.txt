# ibatm_experiments: the render driver and the command-line front end.
file(GLOB IBATM_EXPERIMENT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/run/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/claims/*.cpp)
list(FILTER IBATM_EXPERIMENT_SOURCES EXCLUDE REGEX "/main\\.cpp$")
add_library(ibatm_experiments STATIC ${IBATM_EXPERIMENT_SOURCES})
add_library(ibatm::experiments ALIAS ibatm_experiments)
target_link_libraries(ibatm_experiments PUBLIC ibatm_measures ibatm_core PRIVATE ibatm_warnings)

# What provenance.json records about the build (experiments/provenance.cpp): the
# configuration's flags plus the options every ibatm target compiles with.
string(TOUPPER "${CMAKE_BUILD_TYPE}" IBATM_BUILD_TYPE_UPPER)
string(STRIP "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${IBATM_BUILD_TYPE_UPPER}}" IBATM_CONFIG_FLAGS)
set_source_files_properties(provenance.cpp PROPERTIES COMPILE_DEFINITIONS
  "IBATM_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\";IBATM_CXX_FLAGS=\"${IBATM_CONFIG_FLAGS} -std=c++${CMAKE_CXX_STANDARD} $<JOIN:$<TARGET_PROPERTY:ibatm_options,INTERFACE_COMPILE_OPTIONS>, >\";IBATM_YAML_CPP_VERSION=\"${yaml-cpp_VERSION}\";IBATM_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\"")

add_subdirectory(explorer)

add_executable(ibatm main.cpp)
target_link_libraries(ibatm PRIVATE ibatm_experiments ibatm_explorer ibatm_warnings)
# The binary lands at build/ibatm so that README commands stay short.
set_target_properties(ibatm PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

if(IBATM_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

# Measurement programs (not tests): results/stability/ is made with ibatm_convergence.
add_executable(ibatm_convergence tools/convergence.cpp)
target_link_libraries(ibatm_convergence PRIVATE ibatm_experiments ibatm_vdb_objects ibatm_warnings)
