# Google Benchmark programs (IBATM_BUILD_BENCHMARKS=ON): samples per second of the real
# render path, per mode, measure set, voxel layout and skipping.
find_package(benchmark REQUIRED)
add_executable(ibatm_bench_render render_bench.cpp)
target_link_libraries(ibatm_bench_render PRIVATE ibatm_measures ibatm_core ibatm_vdb_objects benchmark::benchmark
  ibatm_warnings)
target_compile_definitions(ibatm_bench_render PRIVATE IBATM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(ibatm_bench_render PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# One walk for many weight vectors (core/batch_render.h) against separate renders.
add_executable(ibatm_bench_batch batch_bench.cpp)
target_link_libraries(ibatm_bench_batch PRIVATE ibatm_measures ibatm_core benchmark::benchmark ibatm_warnings)
set_target_properties(ibatm_bench_batch PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# The preprocessing passes (core/voxel_passes.h): voxels per second, warm and fresh memory.
add_executable(ibatm_bench_preprocess preprocess_bench.cpp)
target_link_libraries(ibatm_bench_preprocess PRIVATE ibatm_core benchmark::benchmark ibatm_warnings)
set_target_properties(ibatm_bench_preprocess PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# The explorer's weight moves: render, record and composite of one frame (core/weight_cache.h).
add_executable(ibatm_bench_weight_cache weight_cache_bench.cpp)
target_link_libraries(ibatm_bench_weight_cache PRIVATE ibatm_measures ibatm_core benchmark::benchmark ibatm_warnings)
set_target_properties(ibatm_bench_weight_cache PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# What fresh memory costs: first touch in 4 KiB or huge pages, and its release (core/huge_page_allocator.h).
add_executable(ibatm_bench_pages pages_bench.cpp)
target_link_libraries(ibatm_bench_pages PRIVATE ibatm_core benchmark::benchmark ibatm_warnings)
set_target_properties(ibatm_bench_pages PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
