add_executable(morphrender main.cpp golden_compare.cpp)
target_link_libraries(morphrender PRIVATE sparsemorph::sparsemorph sparsemorph_cli)
target_compile_options(morphrender PRIVATE ${SPARSEMORPH_WARNINGS})
