# The sparsemorph library, in three parts a consumer picks (docs/ARCHITECTURE.md):
#   sparsemorph::core    util, vulkan, morph, methods, render: Vulkan, GLM and threads only
#   sparsemorph::assets  assets + scene: glTF (tinygltf with Draco), meshopt, OBJ, image files
#   sparsemorph::tools   contact sheets, asset summaries, the copy probe, the host-allocator setting
# sparsemorph::sparsemorph is all three. Explicit source lists, no globbing; one folder per layer,
# each using only the layers before it.
add_library(sparsemorph_core
  src/methods/cost_model.cpp
  src/methods/cpu_method.cpp
  src/methods/cpu_morph.cpp
  src/methods/dense_attribute_method.cpp
  src/methods/dense_compute_method.cpp
  src/methods/dense_morph.cpp
  src/methods/method_registry.cpp
  src/methods/none_method.cpp
  src/methods/sparse_method.cpp
  src/methods/sparse_vertex_method.cpp
  src/methods/still_triangles.cpp
  src/morph/delta_encoding.cpp
  src/morph/delta_pruning.cpp
  src/morph/gpu_mesh.cpp
  src/morph/morph_batch.cpp
  src/morph/morph_evaluator.cpp
  src/morph/morph_interface_checks.cpp
  src/morph/morph_mesh.cpp
  src/morph/procedural_mesh.cpp
  src/morph/reference_evaluator.cpp
  src/morph/skin_weights.cpp
  src/morph/sparse_builder.cpp
  src/morph/weights_check.cpp
  src/render/camera.cpp
  src/render/cost_calibration.cpp
  src/render/mesh_renderer.cpp
  src/render/offscreen_renderer.cpp
  src/render/render_pipelines.cpp
  src/util/base64.cpp
  src/util/cache_dir.cpp
  src/util/text_format.cpp
  src/vulkan/device_info.cpp
  src/vulkan/device_memory.cpp
  src/vulkan/device_objects.cpp
  src/vulkan/device_profiles.cpp
  src/vulkan/device_requirements.cpp
  src/vulkan/gpu_buffer.cpp
  src/vulkan/gpu_image.cpp
  src/vulkan/memory_budget.cpp
  src/vulkan/vk_check.cpp
  src/vulkan/vk_objects.cpp
  src/vulkan/vulkan_context.cpp)
target_link_libraries(sparsemorph_core
  PUBLIC Vulkan::Vulkan glm::glm Threads::Threads
  PRIVATE $<BUILD_INTERFACE:sparsemorph_shaders>)

add_library(sparsemorph_assets
  src/assets/gltf_loader.cpp
  src/assets/gltf_draco.cpp
  src/assets/gltf_extensions.cpp
  src/assets/gltf_meshopt.cpp
  src/assets/gltf_parse.cpp
  src/assets/gltf_raw.cpp
  src/assets/gltf_scene.cpp
  src/assets/gltf_targets.cpp
  src/assets/image_io.cpp
  src/assets/skinning.cpp
  src/assets/tinygltf_build.cpp
  src/assets/vrm_expressions.cpp
  src/assets/load_asset.cpp
  src/assets/mesh_normals.cpp
  src/assets/obj_loader.cpp
  src/assets/pose_obj.cpp
  src/assets/weight_animation.cpp
  src/scene/framing.cpp
  src/scene/posed_scene.cpp)
target_link_libraries(sparsemorph_assets
  PUBLIC sparsemorph_core
  PRIVATE draco::draco meshoptimizer::meshoptimizer OpenImageIO::OpenImageIO)
# tinygltf's implementation is ours (src/assets/tinygltf_build.cpp, with Draco): every file that
# includes its header must see the same configuration. Images go through OpenImageIO.
target_compile_definitions(sparsemorph_assets PRIVATE TINYGLTF_NO_STB_IMAGE TINYGLTF_NO_STB_IMAGE_WRITE)

add_library(sparsemorph_tools
  src/tools/asset_summary.cpp
  src/tools/contact_sheet.cpp
  src/tools/copy_probe.cpp
  src/tools/host_allocator.cpp)
target_link_libraries(sparsemorph_tools
  PUBLIC sparsemorph_assets
  PRIVATE $<BUILD_INTERFACE:sparsemorph_shaders> OpenImageIO::OpenImageIO)

foreach(part core assets tools)
  target_include_directories(sparsemorph_${part}
    PUBLIC
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE
      ${CMAKE_CURRENT_SOURCE_DIR}/src
      ${PROJECT_SOURCE_DIR}/shaders)
  # C++20 is a usage requirement: the public headers use std::span and designated initializers.
  target_compile_features(sparsemorph_${part} PUBLIC cxx_std_20)
  target_compile_options(sparsemorph_${part} PRIVATE ${SPARSEMORPH_WARNINGS})
  set_target_properties(sparsemorph_${part} PROPERTIES EXPORT_NAME ${part} POSITION_INDEPENDENT_CODE ON
                                                        VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
  add_library(sparsemorph::${part} ALIAS sparsemorph_${part})
endforeach()

# Everything, for the project's own tools and for consumers that want it all.
add_library(sparsemorph INTERFACE)
target_link_libraries(sparsemorph INTERFACE sparsemorph_tools)
add_library(sparsemorph::sparsemorph ALIAS sparsemorph)

# Internal headers for white-box tests of the encoder and the GPU plumbing.
add_library(sparsemorph_internal INTERFACE)
target_include_directories(sparsemorph_internal INTERFACE src ${PROJECT_SOURCE_DIR}/shaders)
target_link_libraries(sparsemorph_internal INTERFACE sparsemorph)

if(SPARSEMORPH_INSTALL)
  include(CMakePackageConfigHelpers)
  # One export set per part, so that a consumer of the core loads no target that names Draco,
  # meshoptimizer or OpenImageIO.
  foreach(part core assets tools)
    set(part_targets sparsemorph_${part})
    if(part STREQUAL "tools")
      list(APPEND part_targets sparsemorph)
    endif()
    install(TARGETS ${part_targets} EXPORT sparsemorph-${part}
            ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
            LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
            RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
    install(EXPORT sparsemorph-${part} NAMESPACE sparsemorph:: FILE sparsemorph-${part}-targets.cmake
            DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sparsemorph)
  endforeach()
  install(DIRECTORY include/sparsemorph DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  # The interface headers shared by C++ and GLSL, for embedders that read the accumulator in their own shaders.
  install(FILES ${PROJECT_SOURCE_DIR}/shaders/morph_interface.h ${PROJECT_SOURCE_DIR}/shaders/morph_decode.glsl
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sparsemorph/shaders)
  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/sparsemorphConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/sparsemorphConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sparsemorph)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/sparsemorphConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples)  # as source
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/sparsemorphConfig.cmake
                ${CMAKE_CURRENT_BINARY_DIR}/sparsemorphConfigVersion.cmake
                ${PROJECT_SOURCE_DIR}/cmake/FixImportedIncludes.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sparsemorph)
endif()
