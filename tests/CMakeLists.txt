# GoogleTest suites, run by ctest. GPU suites run on lavapipe under the validation layer.
include(GoogleTest)

add_executable(cpu_tests
  delta_encoding_test.cpp
  mesh_validation_test.cpp
  procedural_mesh_test.cpp
  reference_evaluator_test.cpp
  sparse_builder_test.cpp)
target_link_libraries(cpu_tests PRIVATE sparsemorph_internal GTest::gtest_main GTest::gmock)
gtest_discover_tests(cpu_tests DISCOVERY_TIMEOUT 60)

add_executable(determinism_helper determinism_helper.cpp)
target_link_libraries(determinism_helper PRIVATE sparsemorph)

add_executable(gpu_tests
  gpu_determinism_test.cpp
  gpu_embedding_test.cpp
  gpu_evaluator_test.cpp
  gpu_harness_test.cpp
  gpu_test_support.cpp)
target_link_libraries(gpu_tests PRIVATE sparsemorph_internal GTest::gtest_main GTest::gmock)
target_compile_definitions(gpu_tests PRIVATE
  SPARSEMORPH_DETERMINISM_HELPER="$<TARGET_FILE:determinism_helper>")
add_dependencies(gpu_tests determinism_helper)
# One process per test: each starts from a fresh instance and device.
gtest_discover_tests(gpu_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS gpu)

add_test(NAME morphdemo_runs COMMAND morphdemo --validation --frames 3)

if(SPARSEMORPH_INSTALL)
  add_test(NAME install_and_consume
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer_test.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(install_and_consume PROPERTIES TIMEOUT 300)
endif()
