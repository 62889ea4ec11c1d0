# Built by tests/install_consumer_test.sh against an installed sparsemorph, as an engine would:
# the core part alone, with the compiler's default C++ standard (the package's targets carry C++20).
cmake_minimum_required(VERSION 3.25)
project(sparsemorph_consumer LANGUAGES CXX)
find_package(sparsemorph 0.1 REQUIRED COMPONENTS core)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE sparsemorph::core)
if(TARGET sparsemorph::assets)
  message(FATAL_ERROR "find_package(sparsemorph COMPONENTS core) defined sparsemorph::assets")
endif()
