# The Python module `sparsemorph` (python3-pybind11, numpy), for the Python that
# -DPython3_EXECUTABLE names; unset, Debian's own /usr/bin/python3 where it exists, whatever
# python3 comes first in PATH (a pyenv one without numpy on this project's machines). The package
# lands in <build>/python/sparsemorph, importable with PYTHONPATH=<build>/python; `cmake --install`
# puts it in that Python's platform library directory (SPARSEMORPH_PYTHON_INSTALL_DIR).
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
endif()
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

# One file per object (python/binding/): marshalling only, the work is the library's.
pybind11_add_module(sparsemorph_python MODULE binding/module.cpp binding/asset.cpp binding/renderer.cpp)
target_include_directories(sparsemorph_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(sparsemorph_python PROPERTIES OUTPUT_NAME _sparsemorph
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/sparsemorph)
target_link_libraries(sparsemorph_python PRIVATE sparsemorph::sparsemorph)
target_compile_options(sparsemorph_python PRIVATE ${SPARSEMORPH_WARNINGS})
# __version__, and what a dataset's manifest records as the library that made each row.
target_compile_definitions(sparsemorph_python PRIVATE SPARSEMORPH_VERSION="${PROJECT_VERSION}")
set(_package_files __init__.py conventions.py dataset.py junit.py png.py regress.py _sparsemorph.pyi py.typed)
foreach(_file IN LISTS _package_files)
  configure_file(sparsemorph/${_file} ${CMAKE_CURRENT_BINARY_DIR}/sparsemorph/${_file} COPYONLY)
endforeach()
set(SPARSEMORPH_PYTHON_DIR ${CMAKE_CURRENT_BINARY_DIR} PARENT_SCOPE)

if(SPARSEMORPH_INSTALL)
  # That Python's platlib (sysconfig), relative to the install prefix where it lies under it (Debian's
  # python3 with prefix /usr/local: lib/python3.X/dist-packages), else to its own prefix (a venv:
  # lib/python3.X/site-packages).
  execute_process(COMMAND ${Python3_EXECUTABLE} -c
    "import os, sys, sysconfig; p = sysconfig.get_path('platlib'); b = sys.argv[1]; print(os.path.relpath(p, b if p.startswith(b.rstrip('/') + '/') else sys.prefix))"
    ${CMAKE_INSTALL_PREFIX} OUTPUT_VARIABLE _platlib OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(SPARSEMORPH_PYTHON_INSTALL_DIR "${_platlib}" CACHE STRING "Where the Python package is installed, relative to the install prefix")
  set(_site ${SPARSEMORPH_PYTHON_INSTALL_DIR})
  install(TARGETS sparsemorph_python LIBRARY DESTINATION ${_site}/sparsemorph)
  foreach(_file IN LISTS _package_files)
    install(FILES sparsemorph/${_file} DESTINATION ${_site}/sparsemorph)
  endforeach()
endif()
