# The concurrency tests alone, under ThreadSanitizer (-DSPARSEMORPH_TSAN=ON; scripts/tsan.sh).
add_executable(tsan_tests ../gpu_concurrency_test.cpp ../gpu_test_support.cpp ../gpu_sparse_checks.cpp)
target_link_libraries(tsan_tests PRIVATE sparsemorph_testing GTest::gtest_main GTest::gmock)
add_test(NAME tsan_concurrency COMMAND tsan_tests)
