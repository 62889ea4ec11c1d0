cmake_minimum_required(VERSION 3.25)
project(sparsemorph VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "GPU-driven sparse blend shapes (morph targets) on Vulkan")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# A default build type for this project's own builds only: a parent project's choice stands.
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type")
endif()

# The parts (docs/ARCHITECTURE.md, "Parts"). The core (sparsemorph::core: Vulkan, GLM, glslang)
# and the scene part (sparsemorph::scene: the asset data model and posing, nothing more) are
# always built; every other part is ON by default only in this project's own build, so that a
# parent project (add_subdirectory, FetchContent) gets the core and asks for the rest.
option(SPARSEMORPH_BUILD_ASSETS "sparsemorph::assets: glTF (tinygltf, Draco, meshoptimizer), OBJ, image files (OpenImageIO)" ${PROJECT_IS_TOP_LEVEL})
option(SPARSEMORPH_BUILD_TOOLS "sparsemorph::tools: contact sheets, asset summaries (needs assets)" ${PROJECT_IS_TOP_LEVEL})
option(SPARSEMORPH_BUILD_APPS "The command-line tools and morphview (needs tools; morphview also GLFW and ImGui)" ${PROJECT_IS_TOP_LEVEL})
option(SPARSEMORPH_BUILD_BENCHMARKS "morphbench, morphsoak, the micro-benchmarks (needs tools)" ${PROJECT_IS_TOP_LEVEL})
option(SPARSEMORPH_BUILD_PYTHON "The Python module (python3-dev, python3-pybind11; needs tools)" ${PROJECT_IS_TOP_LEVEL})
option(SPARSEMORPH_BUILD_TESTS "The test suite (GoogleTest; needs apps)" ${PROJECT_IS_TOP_LEVEL})
option(SPARSEMORPH_INSTALL "Generate install and export rules" ${PROJECT_IS_TOP_LEVEL})
# Instrumented builds, one preset each in CMakePresets.json (asan, tsan, fuzz), which also say
# which parts they build.
option(SPARSEMORPH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SPARSEMORPH_TSAN "Build with ThreadSanitizer and add the concurrency tests (tests/tsan)" OFF)
option(SPARSEMORPH_FUZZ "Build the libFuzzer targets (tests/fuzz; clang, with ASan + UBSan)" OFF)

function(sparsemorph_part_needs part needed)
  if(SPARSEMORPH_BUILD_${part} AND NOT SPARSEMORPH_BUILD_${needed})
    message(FATAL_ERROR "SPARSEMORPH_BUILD_${part} needs SPARSEMORPH_BUILD_${needed}=ON")
  endif()
endfunction()
sparsemorph_part_needs(TOOLS ASSETS)
foreach(part APPS BENCHMARKS PYTHON)
  sparsemorph_part_needs(${part} TOOLS)
endforeach()
sparsemorph_part_needs(TESTS APPS)
if((SPARSEMORPH_FUZZ OR SPARSEMORPH_TSAN) AND NOT SPARSEMORPH_BUILD_ASSETS)
  message(FATAL_ERROR "SPARSEMORPH_FUZZ and SPARSEMORPH_TSAN need SPARSEMORPH_BUILD_ASSETS=ON")
endif()

if(SPARSEMORPH_SANITIZE OR SPARSEMORPH_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SPARSEMORPH_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(SPARSEMORPH_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

# Every dependency is a Debian 12 package listed in packages.txt; each is looked up only for the
# parts that use it.
find_package(Vulkan REQUIRED COMPONENTS glslangValidator)
find_package(glm REQUIRED)
find_package(Threads REQUIRED)
if(SPARSEMORPH_BUILD_ASSETS)
  find_package(TinyGLTF REQUIRED)  # its header; the implementation is compiled with Draco (engine/src/assets/tinygltf_build.cpp)
  find_package(draco REQUIRED)
  find_package(meshoptimizer REQUIRED)  # EXT_meshopt_compression (engine/src/assets/gltf_meshopt.cpp)
  find_package(OpenImageIO REQUIRED)
  include(cmake/FixImportedIncludes.cmake)
  # Debian's OpenImageIO target lists /usr/include/opencv4, which exists only with OpenCV's -dev
  # package (hundreds of MB we do not use); CMake refuses imported targets with missing paths.
  sparsemorph_drop_missing_include_dirs(OpenImageIO::OpenImageIO)
endif()

if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set(SPARSEMORPH_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
      -Wno-missing-field-initializers)  # Vulkan structs are brace-initialized with just sType
  # Source paths (__FILE__ in errors, debug info) relative to the source root, so that no binary
  # carries the path of the tree it was built in.
  set(SPARSEMORPH_PATH_MAP "-ffile-prefix-map=${PROJECT_SOURCE_DIR}/=")
endif()

include(GNUInstallDirs)  # before any target uses CMAKE_INSTALL_INCLUDEDIR
include(cmake/EmbedShaders.cmake)
add_subdirectory(shaders)
add_subdirectory(engine)
if(SPARSEMORPH_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(SPARSEMORPH_TSAN)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests/tsan)
endif()
if(SPARSEMORPH_BUILD_TESTS)  # the bundled asset's generator: the tests check it reproduces assets/head/
  add_subdirectory(assets/generator)
endif()
if(SPARSEMORPH_BUILD_APPS OR SPARSEMORPH_BUILD_BENCHMARKS)
  add_subdirectory(apps/common)
endif()
if(SPARSEMORPH_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(SPARSEMORPH_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
# The Python module; not under the sanitizers (an instrumented module cannot load into python3).
if(SPARSEMORPH_BUILD_PYTHON AND NOT SPARSEMORPH_SANITIZE AND NOT SPARSEMORPH_TSAN)
  add_subdirectory(python)
endif()
if(SPARSEMORPH_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
