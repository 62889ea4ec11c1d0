# The sparsemorph library. Explicit source lists, no globbing.
add_library(sparsemorph
  src/asset_pose.cpp
  src/cpu_morph.cpp
  src/delta_encoding.cpp
  src/dense_morph.cpp
  src/device_requirements.cpp
  src/gltf_loader.cpp
  src/image_io.cpp
  src/gpu_buffer.cpp
  src/morph_evaluator.cpp
  src/morph_method.cpp
  src/obj_loader.cpp
  src/morph_interface_checks.cpp
  src/mesh_normals.cpp
  src/morph_mesh.cpp
  src/procedural_mesh.cpp
  src/reference_evaluator.cpp
  src/renderer.cpp
  src/sparse_builder.cpp
  src/vk_check.cpp
  src/vk_objects.cpp
  src/vulkan_context.cpp
  src/weight_animation.cpp)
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
  PRIVATE $<BUILD_INTERFACE:sparsemorph_shaders> TinyGLTF::TinyGLTF OpenImageIO::OpenImageIO)
target_compile_options(sparsemorph PRIVATE ${SPARSEMORPH_WARNINGS})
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
