# The GLSL side of the library: the renderer's shaders and the interface headers shared with C++
# here, each method's own shaders under methods/<name>/. morph_interface.h is shared with C++
# (engine/src includes it).
# dense-attribute: one vertex module per bound slot count (1..SM_DENSE_ATTRIBUTE_SLOTS) and layout
# (classic, packed), so that a pipeline declares and fetches only the attributes of the targets it
# binds: the count changes the vertex interface. The slot count is read from dense_interface.h, its
# one definition (C++ and GLSL include it too); a change there configures again. Variants that keep
# every interface's size are specialization constants, not modules (sparse-vertex's, SM_SV_SPEC_VARIANT).
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS dense_interface.h)
file(STRINGS dense_interface.h slot_line REGEX "^#define SM_DENSE_ATTRIBUTE_SLOTS [0-9]+")
string(REGEX MATCH "[0-9]+$" SM_DENSE_ATTRIBUTE_SLOTS "${slot_line}")
if(NOT SM_DENSE_ATTRIBUTE_SLOTS)
  message(FATAL_ERROR "shaders/dense_interface.h defines no SM_DENSE_ATTRIBUTE_SLOTS")
endif()
set(dense_attribute_variants)
foreach(slots RANGE 1 ${SM_DENSE_ATTRIBUTE_SLOTS})
  list(APPEND dense_attribute_variants "methods/dense_attribute/mesh_dense_attribute.vert@SM_DENSE_SLOTS=${slots}"
                                       "methods/dense_attribute/mesh_dense_packed.vert@SM_DENSE_SLOTS=${slots}")
endforeach()
sparsemorph_embed_shaders(
  TARGET sparsemorph_shaders
  OUTPUT_DIR "${CMAKE_CURRENT_BINARY_DIR}/spirv"
  INCLUDE_DIRS "${CMAKE_CURRENT_SOURCE_DIR}"
  SOURCES
    methods/sparse/morph_compact.comp
    methods/sparse/morph_accumulate.comp
    methods/sparse/morph_accumulate_packed.comp
    methods/sparse/morph_finalize.comp
    methods/sparse/mesh_fused.vert
    # the sparse passes' 32-bit builds (methods/sparse/sparse_variant.glsl)
    methods/sparse/morph_compact.comp@SM_INT32=int32
    methods/sparse/morph_accumulate.comp@SM_INT32=int32
    methods/sparse/morph_accumulate_packed.comp@SM_INT32=int32
    methods/sparse/morph_finalize.comp@SM_INT32=int32
    methods/sparse/mesh_fused.vert@SM_INT32=int32
    methods/sparse/morph_compact.comp@SM_BASIC=basic
    methods/sparse/morph_accumulate.comp@SM_BASIC=basic
    # accumulate reading the storage segments (records past one texel view), finalize with
    # tangents and skin: each module declares only what it binds (accumulate_pass.glsl)
    methods/sparse/morph_accumulate.comp@SM_STORAGE_RECORDS=storage
    methods/sparse/morph_accumulate_packed.comp@SM_STORAGE_RECORDS=storage
    methods/sparse/morph_accumulate.comp@SM_INT32=int32@SM_STORAGE_RECORDS=storage
    methods/sparse/morph_accumulate_packed.comp@SM_INT32=int32@SM_STORAGE_RECORDS=storage
    methods/sparse/morph_accumulate.comp@SM_BASIC=basic@SM_STORAGE_RECORDS=storage
    methods/sparse/morph_accumulate.comp@SM_STORAGE_RECORDS=storage@SM_ONE_SEGMENT=one
    methods/sparse/morph_accumulate_packed.comp@SM_STORAGE_RECORDS=storage@SM_ONE_SEGMENT=one
    methods/sparse/morph_accumulate.comp@SM_INT32=int32@SM_STORAGE_RECORDS=storage@SM_ONE_SEGMENT=one
    methods/sparse/morph_accumulate_packed.comp@SM_INT32=int32@SM_STORAGE_RECORDS=storage@SM_ONE_SEGMENT=one
    methods/sparse/morph_accumulate.comp@SM_BASIC=basic@SM_STORAGE_RECORDS=storage@SM_ONE_SEGMENT=one
    methods/sparse/morph_finalize.comp@SM_FINALIZE_FULL=full
    methods/sparse/morph_finalize.comp@SM_INT32=int32@SM_FINALIZE_FULL=full
    methods/sparse/morph_finalize.comp@SM_FINALIZE_TANGENTS=tangents
    methods/sparse/morph_finalize.comp@SM_INT32=int32@SM_FINALIZE_TANGENTS=tangents
    methods/sparse/morph_finalize.comp@SM_FINALIZE_SKIN=skin
    methods/sparse/morph_finalize.comp@SM_INT32=int32@SM_FINALIZE_SKIN=skin
    methods/sparse/morph_finalize.comp@SM_FINALIZE_TANGENTS=tangents@SM_FINALIZE_SKIN=skin
    methods/sparse/morph_finalize.comp@SM_INT32=int32@SM_FINALIZE_TANGENTS=tangents@SM_FINALIZE_SKIN=skin
    mesh_vertices.vert
    mesh.frag
    methods/dense_compute/dense_compute.comp
    methods/dense_compute/dense_compute.comp@SM_DENSE_FEW=few
    copy_probe.comp
    methods/sparse_vertex/mesh_sparse_vertex.vert
    methods/sparse_vertex/sparse_vertex_pose.comp
    # records past one texel view, read from a storage buffer
    methods/sparse_vertex/mesh_sparse_vertex.vert@SM_SV_STORAGE_RECORDS=storage
    methods/sparse_vertex/sparse_vertex_pose.comp@SM_SV_STORAGE_RECORDS=storage
    methods/sparse_vertex/sparse_vertex_pose.comp@SM_SV_STORAGE_RECORDS=storage@SM_SV_NO_TANGENTS=plain
    ${dense_attribute_variants})

# One header listing the dense-attribute modules by slot count, for the method.
set(variant_includes "")
set(variant_symbols "")
set(packed_symbols "")
foreach(slots RANGE 1 ${SM_DENSE_ATTRIBUTE_SLOTS})
  string(APPEND variant_includes "#include \"mesh_dense_attribute.vert.${slots}.spv.h\"\n#include \"mesh_dense_packed.vert.${slots}.spv.h\"\n")
  string(APPEND variant_symbols "    k_mesh_dense_attribute_vert_${slots}_spv,\n")
  string(APPEND packed_symbols "    k_mesh_dense_packed_vert_${slots}_spv,\n")
endforeach()
file(CONFIGURE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/spirv/dense_attribute_variants.h" CONTENT
"// Generated by shaders/CMakeLists.txt: the dense-attribute vertex modules, index = slots - 1.
#pragma once
#include <cstdint>
#include <span>
${variant_includes}
inline const std::span<const std::uint32_t> kDenseAttributeVertexShaders[] = {
${variant_symbols}};
inline const std::span<const std::uint32_t> kDensePackedVertexShaders[] = {
${packed_symbols}};
" @ONLY)
