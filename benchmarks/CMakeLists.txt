# morphbench: dense versus sparse morphing, measured (issue 5). It uses the public API only.
find_package(nlohmann_json REQUIRED)
add_executable(morphbench
  morphbench/main.cpp
  morphbench/measure.cpp
  morphbench/reference_probe.cpp
  morphbench/report.cpp
  morphbench/workload.cpp
  morphbench/procedural_skin.cpp)
target_link_libraries(morphbench PRIVATE sparsemorph sparsemorph_testing sparsemorph_cli nlohmann_json::nlohmann_json)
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
