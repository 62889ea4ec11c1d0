cmake_minimum_required(VERSION 3.25)
project(sparsemorph VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "GPU-driven sparse blend shapes (morph targets) on Vulkan")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SPARSEMORPH_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(SPARSEMORPH_BUILD_APPS "Build the command-line tools" ${PROJECT_IS_TOP_LEVEL})
option(SPARSEMORPH_BUILD_BENCHMARKS "Build morphbench" ${PROJECT_IS_TOP_LEVEL})
option(SPARSEMORPH_INSTALL "Generate install and export rules" ${PROJECT_IS_TOP_LEVEL})
option(SPARSEMORPH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# libFuzzer targets (tests/fuzz/, clang only): the library and the targets alone, instrumented and
# under ASan + UBSan; nothing else is built.
option(SPARSEMORPH_FUZZ "Build the libFuzzer targets instead of the project" OFF)

if(SPARSEMORPH_SANITIZE OR SPARSEMORPH_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SPARSEMORPH_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
  foreach(part TESTS APPS BENCHMARKS)
    set(SPARSEMORPH_BUILD_${part} OFF)
  endforeach()
  set(SPARSEMORPH_INSTALL OFF)
endif()

# Every dependency is a Debian 12 package listed in packages.txt.
find_package(Vulkan REQUIRED COMPONENTS glslangValidator)
find_package(glm REQUIRED)
find_package(glfw3 REQUIRED)
find_package(TinyGLTF REQUIRED)  # its header; the implementation is compiled with Draco (engine/src/assets/tinygltf_build.cpp)
find_package(draco REQUIRED)
find_package(meshoptimizer REQUIRED)  # EXT_meshopt_compression (engine/src/assets/gltf_meshopt.cpp)
find_package(OpenImageIO REQUIRED)
include(cmake/FixImportedIncludes.cmake)
# Debian's OpenImageIO target lists /usr/include/opencv4, which exists only with OpenCV's -dev
# package (hundreds of MB we do not use); CMake refuses imported targets with missing paths.
sparsemorph_drop_missing_include_dirs(OpenImageIO::OpenImageIO)
find_package(Threads REQUIRED)

if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set(SPARSEMORPH_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
      -Wno-missing-field-initializers)  # Vulkan structs are brace-initialized with just sType
endif()

include(GNUInstallDirs)  # before any target uses CMAKE_INSTALL_INCLUDEDIR
include(cmake/EmbedShaders.cmake)
add_subdirectory(shaders)
add_subdirectory(engine)
if(SPARSEMORPH_FUZZ)
  add_subdirectory(tests/fuzz)
  return()
endif()
add_subdirectory(assets/generator)
if(SPARSEMORPH_BUILD_APPS OR SPARSEMORPH_BUILD_BENCHMARKS)
  add_subdirectory(apps/common)
endif()
if(SPARSEMORPH_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(SPARSEMORPH_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(SPARSEMORPH_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
