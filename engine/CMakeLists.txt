# The sparsemorph library, in parts a consumer picks (docs/ARCHITECTURE.md, "Parts"):
#   sparsemorph::core    util, vulkan, morph, methods, render: Vulkan, GLM and threads only
#   sparsemorph::scene   scene: the asset data model, animation sampling, skinning, posed scenes
#                        (the core's dependencies alone)
#   sparsemorph::assets  assets: glTF (tinygltf with Draco), meshopt, OBJ, image files (SPARSEMORPH_BUILD_ASSETS)
#   sparsemorph::tools   contact sheets, asset summaries (SPARSEMORPH_BUILD_TOOLS)
# sparsemorph::sparsemorph is every part built. Not installed: sparsemorph_testing (testing/: the
# measuring probes the benchmarks use, the fault injection and white-box hooks of the tests). Explicit source lists, no globbing; one folder per layer,
# each using only the layers before it.
add_library(sparsemorph_core
  src/methods/cost_model.cpp
  src/methods/cpu/cpu_method.cpp
  src/methods/cpu/cpu_morph.cpp
  src/methods/dense_attribute/dense_attribute_method.cpp
  src/methods/dense_compute/dense_compute_method.cpp
  src/methods/dense_compute/dense_morph.cpp
  src/methods/method_registry.cpp
  src/methods/none/none_method.cpp
  src/methods/sparse/batch_rule.cpp
  src/methods/sparse/morph_batch.cpp
  src/methods/sparse/morph_batch_readback.cpp
  src/methods/sparse/morph_evaluator.cpp
  src/methods/sparse/morph_interface_checks.cpp
  src/methods/sparse/pass_layouts.cpp
  src/methods/sparse/sparse_method.cpp
  src/methods/sparse_vertex/sparse_vertex_encoding.cpp
  src/methods/sparse_vertex/sparse_vertex_mesh.cpp
  src/methods/sparse_vertex/sparse_vertex_method.cpp
  src/methods/sparse_vertex/still_triangles.cpp
  src/morph/delta_encoding.cpp
  src/morph/packed_records.cpp
  src/morph/target_encoding.cpp
  src/morph/delta_pruning.cpp
  src/morph/gpu_mesh.cpp
  src/morph/morph_mesh.cpp
  src/morph/procedural_mesh.cpp
  src/morph/reference_evaluator.cpp
  src/morph/skin_weights.cpp
  src/morph/sparse_builder.cpp
  src/morph/weights_check.cpp
  src/render/camera.cpp
  src/render/cost_calibration.cpp
  src/render/image.cpp
  src/render/interleaved_rounds.cpp
  src/render/mesh_renderer.cpp
  src/render/offscreen_renderer.cpp
  src/render/render_pipelines.cpp
  src/util/base64.cpp
  src/util/cache_dir.cpp
  src/util/statistics.cpp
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
  src/vulkan/compute_shape.cpp
  src/vulkan/vulkan_context.cpp)
target_link_libraries(sparsemorph_core
  PUBLIC Vulkan::Vulkan glm::glm Threads::Threads
  PRIVATE $<BUILD_INTERFACE:sparsemorph_shaders>)

add_library(sparsemorph_scene
  src/scene/asset.cpp
  src/scene/asset_renderer.cpp
  src/scene/framing.cpp
  src/scene/posed_scene.cpp
  src/scene/skinning.cpp
  src/scene/weight_animation.cpp)
target_link_libraries(sparsemorph_scene PUBLIC sparsemorph_core)
set(sparsemorph_parts core scene)

if(SPARSEMORPH_BUILD_ASSETS)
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
  src/assets/tinygltf_build.cpp
  src/assets/vrm_expressions.cpp
  src/assets/load_asset.cpp
  src/assets/mesh_normals.cpp
  src/assets/obj_loader.cpp
  src/assets/pose_obj.cpp)
target_link_libraries(sparsemorph_assets
  PUBLIC sparsemorph_scene
  PRIVATE draco::draco meshoptimizer::meshoptimizer OpenImageIO::OpenImageIO)
# tinygltf's implementation is ours (src/assets/tinygltf_build.cpp, with Draco): every file that
# includes its header must see the same configuration. Images go through OpenImageIO.
target_compile_definitions(sparsemorph_assets PRIVATE TINYGLTF_NO_STB_IMAGE TINYGLTF_NO_STB_IMAGE_WRITE)
list(APPEND sparsemorph_parts assets)
endif()

if(SPARSEMORPH_BUILD_TOOLS)
add_library(sparsemorph_tools
  src/tools/asset_summary.cpp
  src/tools/compare_report.cpp
  src/tools/contact_sheet.cpp)
target_link_libraries(sparsemorph_tools
  PUBLIC sparsemorph_assets
  PRIVATE OpenImageIO::OpenImageIO)
list(APPEND sparsemorph_parts tools)
endif()

foreach(part IN LISTS sparsemorph_parts)
  target_include_directories(sparsemorph_${part}
    PUBLIC
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE
      ${CMAKE_CURRENT_SOURCE_DIR}/src
      ${PROJECT_SOURCE_DIR}/shaders)
  # C++20 is a usage requirement: the public headers use std::span and designated initializers.
  target_compile_features(sparsemorph_${part} PUBLIC cxx_std_20)
  target_compile_options(sparsemorph_${part} PRIVATE ${SPARSEMORPH_WARNINGS} ${SPARSEMORPH_PATH_MAP})
  set_target_properties(sparsemorph_${part} PROPERTIES EXPORT_NAME ${part} POSITION_INDEPENDENT_CODE ON
                                                        VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
  add_library(sparsemorph::${part} ALIAS sparsemorph_${part})
endforeach()

# Every part built, for the project's own tools and for consumers that want it all.
add_library(sparsemorph INTERFACE)
foreach(part IN LISTS sparsemorph_parts)
  target_link_libraries(sparsemorph INTERFACE sparsemorph_${part})
endforeach()
add_library(sparsemorph::sparsemorph ALIAS sparsemorph)

# What ships nothing: the measuring probes morphbench uses, the tests' fault injection and
# white-box hooks (testing/), and the internal headers (src/) for white-box tests of the encoder
# and the GPU plumbing. Linked by the tests and benchmarks, never installed.
add_library(sparsemorph_testing STATIC testing/copy_probe.cpp testing/sparse_inspection.cpp)
target_include_directories(sparsemorph_testing PUBLIC testing src ${PROJECT_SOURCE_DIR}/shaders)
target_link_libraries(sparsemorph_testing PUBLIC sparsemorph PRIVATE sparsemorph_shaders)
target_compile_options(sparsemorph_testing PRIVATE ${SPARSEMORPH_WARNINGS})

if(SPARSEMORPH_INSTALL)
  include(CMakePackageConfigHelpers)
  # One export set per part, so that a consumer of the core loads no target that names Draco,
  # meshoptimizer or OpenImageIO. The umbrella target goes with the last part built.
  list(GET sparsemorph_parts -1 last_part)
  foreach(part IN LISTS sparsemorph_parts)
    set(part_targets sparsemorph_${part})
    if(part STREQUAL last_part)
      list(APPEND part_targets sparsemorph)
    endif()
    install(TARGETS ${part_targets} EXPORT sparsemorph-${part}
            ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
            LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
            RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
    install(EXPORT sparsemorph-${part} NAMESPACE sparsemorph:: FILE sparsemorph-${part}-targets.cmake
            DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sparsemorph)
  endforeach()
  # The headers of the parts built (a core-only install has no assets.h that would not link).
  set(unbuilt_headers)
  foreach(part assets tools)
    if(NOT part IN_LIST sparsemorph_parts)
      list(APPEND unbuilt_headers PATTERN ${part} EXCLUDE PATTERN ${part}.h EXCLUDE)
    endif()
  endforeach()
  if(NOT "tools" IN_LIST sparsemorph_parts)
    list(APPEND unbuilt_headers PATTERN sparsemorph.h EXCLUDE)  # the umbrella of every part
  endif()
  install(DIRECTORY include/sparsemorph DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} ${unbuilt_headers})
  # The GLSL interfaces: the accumulator's (for engines that read it in their own shaders) and
  # the renderer's vertex interface a method's own vertex program is written against.
  install(FILES ${PROJECT_SOURCE_DIR}/shaders/morph_interface.h ${PROJECT_SOURCE_DIR}/shaders/morph_decode.glsl
                ${PROJECT_SOURCE_DIR}/shaders/render_interface.h ${PROJECT_SOURCE_DIR}/shaders/skin_interface.h
                ${PROJECT_SOURCE_DIR}/shaders/mesh_vertex_interface.glsl ${PROJECT_SOURCE_DIR}/shaders/mesh_skin.glsl
                ${PROJECT_SOURCE_DIR}/shaders/skin_blend.glsl
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sparsemorph/shaders)
  string(REPLACE ";" " " SPARSEMORPH_INSTALLED_PARTS "${sparsemorph_parts}")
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
