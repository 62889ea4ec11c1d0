# A scene built in code and posed offscreen, against an installed sparsemorph's scene part alone
# (tests/core_only_test.sh builds it from a core-only install, and as a subproject).
cmake_minimum_required(VERSION 3.25)
project(sparsemorph_pose LANGUAGES CXX)
if(NOT TARGET sparsemorph::scene)  # a parent that added sparsemorph as a subproject has it already
  find_package(sparsemorph 0.1 REQUIRED COMPONENTS scene)
endif()
add_executable(pose main.cpp)
target_link_libraries(pose PRIVATE sparsemorph::scene)
