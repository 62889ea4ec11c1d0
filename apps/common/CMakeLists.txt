# The command-line parsing the tools share (apps/ and benchmarks/morphbench).
add_library(sparsemorph_cli STATIC cli_options.cpp host_allocator.cpp)
target_include_directories(sparsemorph_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sparsemorph_cli PUBLIC sparsemorph::sparsemorph)
target_compile_options(sparsemorph_cli PRIVATE ${SPARSEMORPH_WARNINGS})
