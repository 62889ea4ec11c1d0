# Built by tests/install_consumer_test.sh against an installed sparsemorph, as an engine would.
cmake_minimum_required(VERSION 3.25)
project(sparsemorph_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(sparsemorph 0.1 REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE sparsemorph::sparsemorph)
