# morphview: the interactive viewer (GLFW window, Vulkan swapchain, Dear ImGui panels). Built when
# GLFW and Debian's libimgui-dev (1.86, with its GLFW and Vulkan backends) are found.
# The panels' rules (sliders, pairs, solo, scripts) build without them, for the tests.
add_library(morphview_state STATIC viewer_state.cpp)
target_include_directories(morphview_state PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(morphview_state PUBLIC sparsemorph::sparsemorph)
target_compile_options(morphview_state PRIVATE ${SPARSEMORPH_WARNINGS})

find_package(glfw3 QUIET)
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(IMGUI QUIET IMPORTED_TARGET imgui)
endif()
if(NOT glfw3_FOUND OR NOT IMGUI_FOUND)
  message(STATUS "morphview is not built: it needs libglfw3-dev and libimgui-dev")
  return()
endif()
add_executable(morphview main.cpp swapchain.cpp viewer_app.cpp viewer_frame.cpp viewer_ui.cpp)
# Public headers only (sparsemorph/vulkan/device_objects.h for its depth images, read-back and barriers).
target_link_libraries(morphview PRIVATE morphview_state sparsemorph_cli sparsemorph::sparsemorph glfw PkgConfig::IMGUI)
target_compile_options(morphview PRIVATE ${SPARSEMORPH_WARNINGS})
