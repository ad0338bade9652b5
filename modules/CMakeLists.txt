# Shared modules that the ibatm executable dlopen()s on first use (core/module_loader.h),
# for libraries that cost much to load and that few commands need; the entry of each is
# a table declared in its *_abi.h.

# libibatm_oiio.so: OpenImageIO, for reading formats other than EXR/PNG and montage text.
add_library(ibatm_oiio_module MODULE oiio/oiio_module.cpp)
target_include_directories(ibatm_oiio_module PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(ibatm_oiio_module PRIVATE OpenImageIO::OpenImageIO ibatm_options ibatm_warnings)
set_target_properties(ibatm_oiio_module PROPERTIES OUTPUT_NAME ibatm_oiio PREFIX lib
  LIBRARY_OUTPUT_DIRECTORY ${IBATM_MODULE_OUTPUT_DIR}
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

# libibatm_vdb.so: ibatm's OpenVDB code (VdbField's implementation, the .vdb reader,
# MacroGrid's VDB constructor). It links OpenVDB but not ibatm_core: its calls into core
# bind to the executable that loads it (ENABLE_EXPORTS). Programs that link core
# statically and want .vdb volumes without the module (the tests, the benchmarks) link
# ibatm_vdb_objects and OpenVDB instead.
add_library(ibatm_vdb_objects OBJECT ${IBATM_OPENVDB_SOURCES} ${PROJECT_SOURCE_DIR}/core/macro_grid.cpp
  vdb/vdb_module.cpp)
target_include_directories(ibatm_vdb_objects PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(ibatm_vdb_objects PRIVATE IBATM_VDB_MODULE=1)
target_link_libraries(ibatm_vdb_objects PUBLIC OpenVDB::openvdb TBB::tbb ibatm_options PRIVATE ibatm_warnings)
set_target_properties(ibatm_vdb_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(ibatm_vdb_module MODULE $<TARGET_OBJECTS:ibatm_vdb_objects>)
target_link_libraries(ibatm_vdb_module PRIVATE OpenVDB::openvdb TBB::tbb ibatm_options)
set_target_properties(ibatm_vdb_module PROPERTIES OUTPUT_NAME ibatm_vdb PREFIX lib
  LIBRARY_OUTPUT_DIRECTORY ${IBATM_MODULE_OUTPUT_DIR})
