# Writes build_info.h: the commit morphbench was built from and how (benchmarks/CMakeLists.txt).
# -DSOURCE_DIR, -DOUT, -DDESCRIPTION. Outside a git checkout the commit is "unknown".
execute_process(COMMAND git -C "${SOURCE_DIR}" rev-parse --short=12 HEAD OUTPUT_VARIABLE commit
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE failed)
if(failed OR commit STREQUAL "")
  set(commit "unknown")
else()
  execute_process(COMMAND git -C "${SOURCE_DIR}" status --porcelain --untracked-files=no OUTPUT_VARIABLE changes
                  ERROR_QUIET)
  if(NOT changes STREQUAL "")
    string(APPEND commit "+dirty")
  endif()
endif()
file(WRITE "${OUT}.tmp" "#pragma once\n// Written by build_info.cmake at build time.\n"
     "#define MORPHBENCH_COMMIT \"${commit}\"\n#define MORPHBENCH_BUILD \"${DESCRIPTION}\"\n")
file(COPY_FILE "${OUT}.tmp" "${OUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUT}.tmp")
