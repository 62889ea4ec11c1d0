add_executable(morphdemo main.cpp)
target_link_libraries(morphdemo PRIVATE sparsemorph::sparsemorph sparsemorph_cli)
target_compile_options(morphdemo PRIVATE ${SPARSEMORPH_WARNINGS})
