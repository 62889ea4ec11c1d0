# The sparsemorph library. Explicit source lists, no globbing.
# One folder per layer (docs/ARCHITECTURE.md); each uses only the layers listed before it.
add_library(sparsemorph
  src/assets/gltf_loader.cpp
  src/assets/gltf_draco.cpp
  src/assets/gltf_extensions.cpp
  src/assets/gltf_meshopt.cpp
  src/assets/gltf_raw.cpp
  src/assets/gltf_scene.cpp
  src/assets/skinning.cpp
  src/assets/tinygltf_build.cpp
  src/assets/vrm_expressions.cpp
  src/assets/load_asset.cpp
  src/assets/mesh_normals.cpp
  src/assets/obj_loader.cpp
  src/assets/pose_obj.cpp
  src/assets/weight_animation.cpp
  src/methods/cpu_method.cpp
  src/methods/cpu_morph.cpp
  src/methods/dense_attribute_method.cpp
  src/methods/dense_compute_method.cpp
  src/methods/dense_morph.cpp
  src/methods/method_registry.cpp
  src/methods/none_method.cpp
  src/methods/sparse_method.cpp
  src/morph/delta_encoding.cpp
  src/morph/delta_pruning.cpp
  src/morph/morph_batch.cpp
  src/morph/morph_evaluator.cpp
  src/morph/morph_interface_checks.cpp
  src/morph/morph_mesh.cpp
  src/morph/reference_evaluator.cpp
  src/morph/skin_weights.cpp
  src/morph/sparse_builder.cpp
  src/morph/weights_check.cpp
  src/render/camera.cpp
  src/render/image_io.cpp
  src/render/mesh_renderer.cpp
  src/render/offscreen_renderer.cpp
  src/render/render_pipelines.cpp
  src/scene/posed_scene.cpp
  src/tools/asset_summary.cpp
  src/tools/contact_sheet.cpp
  src/tools/copy_probe.cpp
  src/tools/cost_model.cpp
  src/tools/procedural_mesh.cpp
  src/util/base64.cpp
  src/util/text_format.cpp
  src/vulkan/device_requirements.cpp
  src/vulkan/gpu_buffer.cpp
  src/vulkan/gpu_image.cpp
  src/vulkan/host_allocator.cpp
  src/vulkan/memory_budget.cpp
  src/vulkan/vk_check.cpp
  src/vulkan/vk_objects.cpp
  src/vulkan/vulkan_context.cpp)
add_library(sparsemorph::sparsemorph ALIAS sparsemorph)

target_include_directories(sparsemorph
  PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE
    ${CMAKE_CURRENT_SOURCE_DIR}/src
    ${PROJECT_SOURCE_DIR}/shaders)
target_link_libraries(sparsemorph
  PUBLIC Vulkan::Vulkan glm::glm Threads::Threads
  PRIVATE $<BUILD_INTERFACE:sparsemorph_shaders> draco::draco meshoptimizer::meshoptimizer OpenImageIO::OpenImageIO)
target_compile_options(sparsemorph PRIVATE ${SPARSEMORPH_WARNINGS})
# tinygltf's implementation is ours (src/assets/tinygltf_build.cpp, with Draco): every file that
# includes its header must see the same configuration. Images go through OpenImageIO.
target_compile_definitions(sparsemorph PRIVATE TINYGLTF_NO_STB_IMAGE TINYGLTF_NO_STB_IMAGE_WRITE)
set_target_properties(sparsemorph PROPERTIES POSITION_INDEPENDENT_CODE ON
                                             VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})

# Internal headers for white-box tests of the encoder and the GPU plumbing.
add_library(sparsemorph_internal INTERFACE)
target_include_directories(sparsemorph_internal INTERFACE src ${PROJECT_SOURCE_DIR}/shaders)
target_link_libraries(sparsemorph_internal INTERFACE sparsemorph)

if(SPARSEMORPH_INSTALL)
  include(CMakePackageConfigHelpers)
  install(TARGETS sparsemorph EXPORT sparsemorphTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY include/sparsemorph DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT sparsemorphTargets NAMESPACE sparsemorph::
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sparsemorph)
  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/sparsemorphConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/sparsemorphConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sparsemorph)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/sparsemorphConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/sparsemorphConfig.cmake
                ${CMAKE_CURRENT_BINARY_DIR}/sparsemorphConfigVersion.cmake
                ${PROJECT_SOURCE_DIR}/cmake/FixImportedIncludes.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sparsemorph)
endif()
