# morphbench: dense versus sparse morphing, measured (issue 5). It uses the public API only.
find_package(nlohmann_json REQUIRED)
# Two runs compared (--compare): the statistics and the comparison, apart so that the unit tests
# (tests/morphbench_compare_test.cpp) link them without a device.
add_library(morphbench_compare STATIC morphbench/significance.cpp morphbench/compare_runs.cpp morphbench/html_report.cpp)
target_include_directories(morphbench_compare PUBLIC morphbench)
target_link_libraries(morphbench_compare PUBLIC sparsemorph::core sparsemorph::tools nlohmann_json::nlohmann_json)
target_compile_options(morphbench_compare PRIVATE ${SPARSEMORPH_WARNINGS})
# The build a --json run records: the commit (marked +dirty with uncommitted changes), the build
# type and compiler, written at every build and rewritten only when it changes.
add_custom_target(morphbench_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/build_info.h
          "-DDESCRIPTION=${CMAKE_BUILD_TYPE} ${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}$<$<BOOL:${SPARSEMORPH_SANITIZE}>: asan+ubsan>"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/morphbench/build_info.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/build_info.h VERBATIM)
add_executable(morphbench
  morphbench/main.cpp
  morphbench/measure.cpp
  morphbench/reference_probe.cpp
  morphbench/report.cpp
  morphbench/workload.cpp
  morphbench/procedural_skin.cpp)
add_dependencies(morphbench morphbench_build_info)
target_include_directories(morphbench PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(morphbench PRIVATE sparsemorph sparsemorph_testing sparsemorph_cli morphbench_compare
                                         nlohmann_json::nlohmann_json)
target_compile_options(morphbench PRIVATE ${SPARSEMORPH_WARNINGS})
target_compile_definitions(morphbench PRIVATE SPARSEMORPH_BUNDLED_ASSET="${PROJECT_SOURCE_DIR}/assets/head/head.glb")

# Google Benchmark micro-benchmarks of the host-side paths (benchmarks/micro/).
find_package(benchmark REQUIRED)
add_executable(micro_benchmarks micro/cpu_paths.cpp)
target_link_libraries(micro_benchmarks PRIVATE sparsemorph benchmark::benchmark)
target_compile_options(micro_benchmarks PRIVATE ${SPARSEMORPH_WARNINGS})

# morphsoak: 100,000 evaluations with random (and non-finite) weights, checked against the
# reference, memory flat (docs/TESTING.md, "Soak"). A short run is a test.
add_executable(morphsoak soak/soak.cpp)
target_link_libraries(morphsoak PRIVATE sparsemorph)
target_compile_options(morphsoak PRIVATE ${SPARSEMORPH_WARNINGS})
