# The Python module `import ibatm` (pybind11, README.md here): the package folder ibatm/
# holds the Python layer (__init__.py) and the compiled extension _ibatm. It is
# assembled in <build>/python/ (the tests put that on PYTHONPATH) and installed by
# `cmake --install` into IBATM_PYTHON_INSTALL_DIR under the prefix, where Debian's
# python3 looks (/usr/local/lib/python3.X/dist-packages for the default prefix).
file(GLOB IBATM_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# NO_EXTRAS: no LTO and no stripping, so the module links the libraries as ibatm does.
pybind11_add_module(ibatm_python MODULE NO_EXTRAS ${IBATM_PYTHON_SOURCES})
set(IBATM_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/ibatm)
set_target_properties(ibatm_python PROPERTIES OUTPUT_NAME _ibatm
  LIBRARY_OUTPUT_DIRECTORY ${IBATM_PYTHON_PACKAGE_DIR})
target_link_libraries(ibatm_python PRIVATE ibatm_experiments ibatm_warnings)
configure_file(ibatm/__init__.py ${IBATM_PYTHON_PACKAGE_DIR}/__init__.py COPYONLY)

set(IBATM_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
  CACHE STRING "Where `cmake --install` puts the ibatm package, relative to the prefix")
install(TARGETS ibatm_python LIBRARY DESTINATION ${IBATM_PYTHON_INSTALL_DIR}/ibatm)
install(FILES ibatm/__init__.py DESTINATION ${IBATM_PYTHON_INSTALL_DIR}/ibatm)
