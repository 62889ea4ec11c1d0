# The GLSL side of the library. morph_interface.h is shared with C++ (engine/src includes it).
sparsemorph_embed_shaders(
  TARGET sparsemorph_shaders
  OUTPUT_DIR "${CMAKE_CURRENT_BINARY_DIR}/spirv"
  INCLUDE_DIRS "${CMAKE_CURRENT_SOURCE_DIR}"
  SOURCES
    morph_compact.comp
    morph_accumulate.comp
    morph_finalize.comp
    mesh_fused.vert
    mesh_finalized.vert
    mesh.frag
    dense_compute.comp
    mesh_dense_attribute.vert)
