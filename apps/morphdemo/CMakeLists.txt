add_executable(morphdemo main.cpp)
# sparsemorph_testing: the demo prints what the GPU compaction decided (SparseInspection).
target_link_libraries(morphdemo PRIVATE sparsemorph::sparsemorph sparsemorph_testing sparsemorph_cli)
target_compile_options(morphdemo PRIVATE ${SPARSEMORPH_WARNINGS})
