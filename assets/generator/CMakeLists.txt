# The generator of the bundled asset. Its output is committed under assets/head/; the test suite
# checks that the generator reproduces those files byte for byte.
add_executable(make_head_asset main.cpp head_asset.cpp head_model.cpp head_surface.cpp head_targets.cpp head_texture.cpp)
target_link_libraries(make_head_asset PRIVATE sparsemorph_testing)
add_custom_target(update_assets
  COMMAND make_head_asset ${CMAKE_CURRENT_SOURCE_DIR}/../head
  COMMENT "Regenerating assets/head/ in the source tree"
  VERBATIM)
