# morphbench: dense versus sparse morphing, measured (issue 5). It uses the library's internal
# buffer and pipeline helpers for its copy-shader reference, hence sparsemorph_internal.
sparsemorph_embed_shaders(
  TARGET morphbench_shaders
  OUTPUT_DIR "${CMAKE_CURRENT_BINARY_DIR}/spirv"
  INCLUDE_DIRS "${PROJECT_SOURCE_DIR}/shaders"
  SOURCES morphbench/copy_probe.comp)

find_package(nlohmann_json REQUIRED)
add_executable(morphbench
  morphbench/main.cpp
  morphbench/measure.cpp
  morphbench/reference_probe.cpp
  morphbench/report.cpp
  morphbench/workload.cpp)
target_link_libraries(morphbench PRIVATE sparsemorph_internal morphbench_shaders nlohmann_json::nlohmann_json)
target_compile_options(morphbench PRIVATE ${SPARSEMORPH_WARNINGS})
target_compile_definitions(morphbench PRIVATE SPARSEMORPH_BUNDLED_ASSET="${PROJECT_SOURCE_DIR}/assets/head/head.glb")

# Google Benchmark micro-benchmarks of the host-side paths (benchmarks/micro/).
find_package(benchmark REQUIRED)
add_executable(micro_benchmarks micro/cpu_paths.cpp)
target_link_libraries(micro_benchmarks PRIVATE sparsemorph_internal benchmark::benchmark)
target_compile_options(micro_benchmarks PRIVATE ${SPARSEMORPH_WARNINGS})
