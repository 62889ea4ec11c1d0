# Compiles GLSL to SPIR-V with glslangValidator at build time and turns each module into a
# C++ header holding a uint32_t array, so the library needs no shader files at run time.
#
# sparsemorph_embed_shaders(TARGET <name> OUTPUT_DIR <dir> INCLUDE_DIRS <dirs...> SOURCES <files...>)
# creates an INTERFACE target <name> whose include directory holds <file-name>.spv.h per source,
# each defining `k_<stem>_<stage>_spv` (for example morph_compact.comp -> k_morph_compact_comp_spv).
# A source written `<file>@<NAME>=<VALUE>` is compiled with -D<NAME>=<VALUE> into
# <file-name>.<VALUE>.spv.h, symbol `k_<stem>_<stage>_<VALUE>_spv` (one module per variant);
# `<file>@<A>=<X>@<B>=<Y>` defines both, into <file-name>.<X>.<Y>.spv.h (`k_..._<X>_<Y>_spv`).
function(sparsemorph_embed_shaders)
  cmake_parse_arguments(ARG "" "TARGET;OUTPUT_DIR" "INCLUDE_DIRS;SOURCES" ${ARGN})
  set(headers)
  set(include_flags)
  foreach(dir IN LISTS ARG_INCLUDE_DIRS)
    list(APPEND include_flags "-I${dir}")
  endforeach()
  foreach(entry IN LISTS ARG_SOURCES)
    set(define_flags)
    set(suffix "")
    set(src "${entry}")
    if(entry MATCHES "^([^@]+)((@[A-Za-z_][A-Za-z0-9_]*=[A-Za-z0-9_]+)+)$")
      set(src "${CMAKE_MATCH_1}")
      string(REGEX MATCHALL "@[A-Za-z_][A-Za-z0-9_]*=[A-Za-z0-9_]+" pairs "${CMAKE_MATCH_2}")
      foreach(pair IN LISTS pairs)
        string(REGEX MATCH "^@([A-Za-z_][A-Za-z0-9_]*)=([A-Za-z0-9_]+)$" unused "${pair}")
        list(APPEND define_flags "-D${CMAKE_MATCH_1}=${CMAKE_MATCH_2}")
        string(APPEND suffix ".${CMAKE_MATCH_2}")
      endforeach()
    elseif(entry MATCHES "@")
      message(FATAL_ERROR "shader variant '${entry}': write <file>@<NAME>=<VALUE>[@<NAME>=<VALUE>...]")
    endif()
    get_filename_component(src_abs "${src}" ABSOLUTE)
    get_filename_component(name "${src}" NAME)
    string(REPLACE "." "_" symbol "k_${name}${suffix}_spv")
    set(out "${ARG_OUTPUT_DIR}/${name}${suffix}.spv.h")
    add_custom_command(
      OUTPUT "${out}"
      COMMAND "${Vulkan_GLSLANG_VALIDATOR_EXECUTABLE}" --target-env vulkan1.2 ${include_flags} ${define_flags}
              --vn "${symbol}" --depfile "${out}.d" -o "${out}" "${src_abs}"
      DEPENDS "${src_abs}"
      DEPFILE "${out}.d"
      COMMENT "glslang: ${name} -> SPIR-V"
      VERBATIM)
    list(APPEND headers "${out}")
  endforeach()
  add_custom_target(${ARG_TARGET}_spirv DEPENDS ${headers})
  add_library(${ARG_TARGET} INTERFACE)
  target_include_directories(${ARG_TARGET} INTERFACE "$<BUILD_INTERFACE:${ARG_OUTPUT_DIR}>")
  add_dependencies(${ARG_TARGET} ${ARG_TARGET}_spirv)
endfunction()
