# libFuzzer targets (-DSPARSEMORPH_FUZZ=ON, with clang): one executable per entry of
# fuzz_entries.h. scripts/fuzz.sh builds them, makes the seed corpora and runs each for a bounded
# time; docs/TESTING.md has the longer run. Every input that broke one is kept under
# regressions/<target>/ and replayed by cpu_tests (fuzz_regression_test.cpp) in every build.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "SPARSEMORPH_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
add_library(sparsemorph_fuzz_entries STATIC fuzz_entries.cpp)
target_link_libraries(sparsemorph_fuzz_entries PUBLIC sparsemorph_testing)
foreach(target gltf glb obj sparse animation)
  add_executable(fuzz_${target} fuzz_main.cpp)
  target_compile_definitions(fuzz_${target} PRIVATE SM_FUZZ_TARGET="${target}")
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${target} PRIVATE sparsemorph_fuzz_entries)
endforeach()
