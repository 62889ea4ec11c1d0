# The Python module `sparsemorph` (python3-pybind11, numpy): built against Debian's own
# /usr/bin/python3, whatever python3 comes first in PATH (a pyenv one without numpy on this
# project's machines). The package lands in <build>/python/sparsemorph, importable with
# PYTHONPATH=<build>/python; `cmake --install` puts it in that Python's site-packages.
set(SPARSEMORPH_PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "the Python the module is built for")
set(Python3_EXECUTABLE ${SPARSEMORPH_PYTHON_EXECUTABLE})
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(NOT Python3_FOUND)
  message(STATUS "sparsemorph: no Python 3 development files (python3-dev): the Python module is not built")
  return()
endif()
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pybind11; print(pybind11.get_cmake_dir())"
                OUTPUT_VARIABLE _pybind11_dir OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
find_package(pybind11 CONFIG HINTS ${_pybind11_dir})
if(NOT pybind11_FOUND)
  message(STATUS "sparsemorph: no pybind11 for ${Python3_EXECUTABLE} (python3-pybind11): the Python module is not built")
  return()
endif()

pybind11_add_module(sparsemorph_python MODULE sparsemorph_module.cpp)
set_target_properties(sparsemorph_python PROPERTIES OUTPUT_NAME _sparsemorph
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/sparsemorph)
target_link_libraries(sparsemorph_python PRIVATE sparsemorph::sparsemorph)
target_compile_options(sparsemorph_python PRIVATE ${SPARSEMORPH_WARNINGS})
# __version__, and what a dataset's manifest records as the library that made each row.
target_compile_definitions(sparsemorph_python PRIVATE SPARSEMORPH_VERSION="${PROJECT_VERSION}")
set(_package_files __init__.py conventions.py dataset.py png.py regress.py)
foreach(_file IN LISTS _package_files)
  configure_file(sparsemorph/${_file} ${CMAKE_CURRENT_BINARY_DIR}/sparsemorph/${_file} COPYONLY)
endforeach()
set(SPARSEMORPH_PYTHON_DIR ${CMAKE_CURRENT_BINARY_DIR} PARENT_SCOPE)

if(SPARSEMORPH_INSTALL)
  # Debian's python3 looks in <prefix>/lib/python3.X/dist-packages for prefix /usr/local.
  set(_site lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
  install(TARGETS sparsemorph_python LIBRARY DESTINATION ${_site}/sparsemorph)
  foreach(_file IN LISTS _package_files)
    install(FILES sparsemorph/${_file} DESTINATION ${_site}/sparsemorph)
  endforeach()
endif()
