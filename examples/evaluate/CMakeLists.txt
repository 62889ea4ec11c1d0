# The headless evaluator example, built against an installed sparsemorph as an engine would
# (tests/install_consumer_test.sh builds and runs it): the core part alone, at the compiler's
# default C++ standard (the package's targets carry C++20).
cmake_minimum_required(VERSION 3.25)
project(sparsemorph_evaluate LANGUAGES CXX)
find_package(sparsemorph 0.1 REQUIRED COMPONENTS core)   # or COMPONENTS scene assets tools
add_executable(evaluate main.cpp)
target_link_libraries(evaluate PRIVATE sparsemorph::core)  # carries C++20 with it
