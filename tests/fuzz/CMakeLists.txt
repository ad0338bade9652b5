# libFuzzer targets (-DIBATM_BUILD_FUZZERS=ON with clang; scripts/fuzz.sh builds and runs
# them). Each fuzz_<name>.cpp is one target, ibatm_fuzz_<name>.
file(GLOB fuzz_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src ${fuzz_srcs})
  get_filename_component(name ${src} NAME_WE)
  add_executable(ibatm_${name} ${src})
  target_link_libraries(ibatm_${name} PRIVATE ibatm_experiments ibatm_vdb_objects ibatm_warnings)  # .vdb without the module
  target_include_directories(ibatm_${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_options(ibatm_${name} PRIVATE -fsanitize=fuzzer)
endforeach()

# The raw and NRRD seed corpora, built in code (fuzz/seeds.h) rather than kept as files.
add_executable(ibatm_fuzz_write_seeds write_seeds.cpp)
target_link_libraries(ibatm_fuzz_write_seeds PRIVATE ZLIB::ZLIB ibatm_warnings)
target_include_directories(ibatm_fuzz_write_seeds PRIVATE ${PROJECT_SOURCE_DIR}/tests)
