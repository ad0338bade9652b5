# Shared modules that the ibatm executable dlopen()s on first use (core/module_loader.h),
# for libraries that cost much to load and that few commands need. Each links its
# library and nothing of ibatm; its interface is a C table (*_abi.h).
set(IBATM_MODULE_OUTPUT_DIR ${PROJECT_BINARY_DIR} CACHE INTERNAL "where the build puts ibatm's modules")

# libibatm_oiio.so: OpenImageIO, for reading formats other than EXR/PNG and montage text.
add_library(ibatm_oiio_module MODULE oiio/oiio_module.cpp)
target_include_directories(ibatm_oiio_module PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(ibatm_oiio_module PRIVATE OpenImageIO::OpenImageIO ibatm_options ibatm_warnings)
set_target_properties(ibatm_oiio_module PROPERTIES OUTPUT_NAME ibatm_oiio PREFIX lib
  LIBRARY_OUTPUT_DIRECTORY ${IBATM_MODULE_OUTPUT_DIR}
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
