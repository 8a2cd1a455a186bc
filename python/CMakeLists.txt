# The package texbake: python/texbake/*.py and the extension _texbake, laid
# out under build/python/texbake so that PYTHONPATH=build/python imports it,
# and installed to PREFIX/lib/python3.X/dist-packages/texbake (on Debian's
# default prefix /usr/local, a folder on Debian's sys.path).
pybind11_add_module(texbake_python module.cpp)
set_target_properties(texbake_python PROPERTIES OUTPUT_NAME _texbake
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/texbake)
target_include_directories(texbake_python PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(texbake_python PRIVATE texbake_cli texbake texbake_warnings)
# The CLI library's HTTP server is not in the module: no dependency on its libraries.
target_link_options(texbake_python PRIVATE "LINKER:--as-needed")

set(texbake_python_files texbake/__init__.py texbake/_texbake.pyi texbake/py.typed)
foreach(f ${texbake_python_files})
  configure_file(${f} ${PROJECT_BINARY_DIR}/python/${f} COPYONLY)
endforeach()

set(TEXBAKE_PYTHON_INSTALL_DIR
    "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages/texbake"
    CACHE STRING "where cmake --install puts the package, under the prefix")
install(TARGETS texbake_python LIBRARY DESTINATION ${TEXBAKE_PYTHON_INSTALL_DIR})
foreach(f ${texbake_python_files})
  install(FILES ${f} DESTINATION ${TEXBAKE_PYTHON_INSTALL_DIR})
endforeach()
