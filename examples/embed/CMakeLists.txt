# The embedding example, built against an installed sparsemorph (tests/install_consumer_test.sh
# builds and runs it): the core and the assets part (glTF loading, PNG writing).
cmake_minimum_required(VERSION 3.25)
project(sparsemorph_embed LANGUAGES CXX)
find_package(sparsemorph 0.1 REQUIRED COMPONENTS core assets)
add_executable(embed main.cpp)
target_link_libraries(embed PRIVATE sparsemorph::core sparsemorph::assets)
