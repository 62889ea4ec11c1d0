# GoogleTest suites, run by ctest. GPU suites run on lavapipe under the validation layer.
include(GoogleTest)

# The tests and goldens run on lavapipe, whatever else the machine has (the library's default is
# the fastest device present, docs/devices.md; the goldens are lavapipe's pixels):
# SPARSEMORPH_DEVICE=llvmpipe, set here for the tests ctest runs itself and by gpu_test_support.cpp
# for gpu_tests and every tool it starts.
set(SPARSEMORPH_TEST_ENVIRONMENT "")
set(SPARSEMORPH_TEST_SOURCES "")
if(SPARSEMORPH_SANITIZE)
  # Preload the validation layer and the driver so they stay mapped until exit: their own leaks
  # (lsan.supp) keep their module names. Sanitizer options are compiled into the test programs.
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                  OUTPUT_VARIABLE asan_runtime OUTPUT_STRIP_TRAILING_WHITESPACE)
  find_file(SPARSEMORPH_VALIDATION_LAYER_LIB libVkLayer_khronos_validation.so
            PATHS /usr/lib/x86_64-linux-gnu /usr/lib64 /usr/lib REQUIRED)
  # lavapipe too: its graphics-pipeline state looks leaked once the loader has unloaded it.
  find_file(SPARSEMORPH_LAVAPIPE_LIB libvulkan_lvp.so PATHS /usr/lib/x86_64-linux-gnu /usr/lib64 /usr/lib REQUIRED)
  set(SPARSEMORPH_TEST_ENVIRONMENT
      "LD_PRELOAD=${asan_runtime} ${SPARSEMORPH_VALIDATION_LAYER_LIB} ${SPARSEMORPH_LAVAPIPE_LIB}")
  set(SPARSEMORPH_TEST_SOURCES sanitizer_options.cpp)
  set_source_files_properties(sanitizer_options.cpp PROPERTIES COMPILE_DEFINITIONS
    SPARSEMORPH_LSAN_SUPPRESSIONS="${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
endif()

add_executable(cpu_tests
  bundled_asset_test.cpp
  framing_test.cpp
  cost_model_test.cpp
  delta_encoding_test.cpp
  target_encoding_test.cpp
  packed_records_test.cpp
  gltf_corpus_test.cpp
  skinning_test.cpp
  character_files_test.cpp
  gltf_samples_test.cpp
  load_limits_test.cpp
  mesh_validation_test.cpp
  obj_target_set_test.cpp
  procedural_mesh_test.cpp
  reference_evaluator_test.cpp
  sparse_builder_test.cpp
  viewer_state_test.cpp
  fuzz_regression_test.cpp
  fuzz/fuzz_entries.cpp
  ${SPARSEMORPH_TEST_SOURCES})
target_link_libraries(cpu_tests PRIVATE sparsemorph_testing morphview_state GTest::gtest_main GTest::gmock)
# Third-party samples stay in ../shared (never copied here); tests skip where it is absent.
target_compile_definitions(cpu_tests PRIVATE
  SPARSEMORPH_GLTF_SAMPLES="${PROJECT_SOURCE_DIR}/../shared/gltf-samples"
  SPARSEMORPH_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets"
  SPARSEMORPH_FUZZ_REGRESSIONS="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions"
  SPARSEMORPH_HEAD_GENERATOR="$<TARGET_FILE:make_head_asset>")
add_dependencies(cpu_tests make_head_asset)
gtest_discover_tests(cpu_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${SPARSEMORPH_TEST_ENVIRONMENT}")

add_executable(determinism_helper determinism_helper.cpp ${SPARSEMORPH_TEST_SOURCES})
target_link_libraries(determinism_helper PRIVATE sparsemorph_testing)

# Chromium's SwiftShader, the second test driver (docs/devices.md; its tests skip where it is absent).
set(SPARSEMORPH_SWIFTSHADER_ICD "/usr/lib/chromium/vk_swiftshader_icd.json" CACHE FILEPATH "SwiftShader's ICD manifest")
add_executable(gpu_tests
  gpu_asset_test.cpp
  gpu_batch_test.cpp
  gpu_determinism_test.cpp
  gpu_embedding_test.cpp
  gpu_evaluator_test.cpp
  gpu_harness_test.cpp
  gpu_heat_map_test.cpp
  gpu_device_features_test.cpp
  gpu_sparse_vertex_test.cpp
  gpu_target_encoding_test.cpp
  gpu_packed_records_test.cpp
  gpu_kernel_builds_test.cpp
  gpu_two_drivers_test.cpp
  gpu_methods_test.cpp
  morphview_test.cpp
  gpu_recording_test.cpp
  gpu_render_test.cpp
  gpu_render_batch_test.cpp
  gpu_dense_attribute_test.cpp
  gpu_skinning_test.cpp
  gpu_finalize_skin_test.cpp
  gpu_device_fault_test.cpp
  gpu_profile_test.cpp
  gpu_concurrency_test.cpp
  morphrender_compare_test.cpp
  morphbench_runs_test.cpp
  gpu_test_support.cpp
  gpu_sparse_checks.cpp
  ${SPARSEMORPH_TEST_SOURCES})
find_package(nlohmann_json REQUIRED)
# A method's own vertex stage, written as a method outside the library would (external_method_test).
sparsemorph_embed_shaders(
  TARGET sparsemorph_test_shaders
  OUTPUT_DIR "${CMAKE_CURRENT_BINARY_DIR}/spirv"
  INCLUDE_DIRS "${PROJECT_SOURCE_DIR}/shaders"
  SOURCES shaders/offset_program.vert shaders/out_of_bounds.comp shaders/wide_workgroup.comp)
target_link_libraries(gpu_tests PRIVATE sparsemorph_testing sparsemorph_test_shaders GTest::gtest_main GTest::gmock
                                        nlohmann_json::nlohmann_json)
target_compile_definitions(gpu_tests PRIVATE
  SPARSEMORPH_DETERMINISM_HELPER="$<TARGET_FILE:determinism_helper>"
  SPARSEMORPH_MORPHRENDER="$<TARGET_FILE:morphrender>"
  SPARSEMORPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SPARSEMORPH_GLTF_SAMPLES="${PROJECT_SOURCE_DIR}/../shared/gltf-samples"
  SPARSEMORPH_SWIFTSHADER_ICD="${SPARSEMORPH_SWIFTSHADER_ICD}")
add_dependencies(gpu_tests determinism_helper morphrender)
# Methods written outside the library: this executable sees the installed headers only (it links
# sparsemorph, not sparsemorph_testing, so no engine/src header is on its include path), and its
# shader includes only the GLSL interface the package installs.
add_executable(external_method_tests external_method_test.cpp gpu_test_support.cpp ${SPARSEMORPH_TEST_SOURCES})
target_link_libraries(external_method_tests PRIVATE sparsemorph sparsemorph_test_shaders GTest::gtest_main GTest::gmock)
target_compile_options(external_method_tests PRIVATE ${SPARSEMORPH_WARNINGS})
gtest_discover_tests(external_method_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 600 LABELS gpu ENVIRONMENT "${SPARSEMORPH_TEST_ENVIRONMENT}")
# morphbench --compare's statistics and comparison, without a device.
if(TARGET morphbench_compare)
  add_executable(morphbench_compare_tests morphbench_compare_test.cpp ${SPARSEMORPH_TEST_SOURCES})
  target_link_libraries(morphbench_compare_tests PRIVATE morphbench_compare GTest::gtest_main GTest::gmock)
  target_compile_options(morphbench_compare_tests PRIVATE ${SPARSEMORPH_WARNINGS})
  gtest_discover_tests(morphbench_compare_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${SPARSEMORPH_TEST_ENVIRONMENT}")
endif()
# morphbench's own tests (gpu_methods_test.cpp) skip, saying so, when it is not built.
if(TARGET morphbench)
  target_compile_definitions(gpu_tests PRIVATE SPARSEMORPH_MORPHBENCH="$<TARGET_FILE:morphbench>")
  add_dependencies(gpu_tests morphbench)
endif()
# morphview's tests (under Xvfb) skip, saying so, when it is not built.
if(TARGET morphview)
  target_compile_definitions(gpu_tests PRIVATE SPARSEMORPH_MORPHVIEW="$<TARGET_FILE:morphview>")
  add_dependencies(gpu_tests morphview)
endif()
# One process per test: each starts from a fresh instance and device.
gtest_discover_tests(gpu_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 600 LABELS gpu ENVIRONMENT "${SPARSEMORPH_TEST_ENVIRONMENT}")

# The plot script on real morphbench output: it must write every chart the sweep calls for.
find_program(SPARSEMORPH_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT SPARSEMORPH_SYSTEM_PYTHON)
  find_program(SPARSEMORPH_SYSTEM_PYTHON python3 REQUIRED)
endif()
set(tool_tests morphdemo_runs morphdemo_exit_codes)
if(TARGET morphbench)
  add_test(NAME plot_results_writes_charts
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/plot_results_test.sh $<TARGET_FILE:morphbench>
                   ${SPARSEMORPH_SYSTEM_PYTHON} ${PROJECT_SOURCE_DIR}/benchmarks/plot_results.py)
  set_tests_properties(plot_results_writes_charts PROPERTIES TIMEOUT 300)
  list(APPEND tool_tests plot_results_writes_charts)
endif()
if(TARGET morphsoak)
  # A short soak: 3,000 evaluations, the reference checked every 500, device bytes and RSS flat.
  add_test(NAME morphsoak_short COMMAND morphsoak --evaluations 3000 --check-every 500 --vertices 5000)
  set_tests_properties(morphsoak_short PROPERTIES TIMEOUT 600)
  list(APPEND tool_tests morphsoak_short)
endif()

add_test(NAME morphdemo_runs COMMAND morphdemo --validation --frames 3)
# Every tool's exit codes (apps/common/cli_options.h): 2 for bad usage, a device that is not there
# included (a bad request); 1 when the work fails.
add_test(NAME morphdemo_exit_codes COMMAND bash -c
  "'$<TARGET_FILE:morphdemo>' --device no-such-device --frames 1; [ $? -eq 2 ] && { '$<TARGET_FILE:morphdemo>' --vertices abc; [ $? -eq 2 ]; }")
# The Python module (python/), by pytest under Debian's /usr/bin/python3, against morphrender.
if(TARGET sparsemorph_python)
  add_test(NAME python_tests COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                                     ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set(_morphbench_for_python "")
  if(TARGET morphbench)  # the benchmark page's browser test (test_report_pages.py)
    set(_morphbench_for_python ";SPARSEMORPH_MORPHBENCH=$<TARGET_FILE:morphbench>")
  endif()
  set_tests_properties(python_tests PROPERTIES TIMEOUT 900 LABELS gpu ENVIRONMENT
    "SPARSEMORPH_DEVICE=llvmpipe;SPARSEMORPH_VALIDATION=1;PYTHONPATH=${SPARSEMORPH_PYTHON_DIR};SPARSEMORPH_MORPHRENDER=$<TARGET_FILE:morphrender>;SPARSEMORPH_SOURCE_DIR=${PROJECT_SOURCE_DIR};SPARSEMORPH_GLTF_SAMPLES=${PROJECT_SOURCE_DIR}/../shared/gltf-samples${_morphbench_for_python}")
  # `pip install --no-build-isolation ./python` into a venv, offline, and the installed package drawn.
  add_test(NAME python_pip_install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python_install_test.sh ${PROJECT_SOURCE_DIR}
                                           ${SPARSEMORPH_PYTHON_DIR})
  set_tests_properties(python_pip_install PROPERTIES TIMEOUT 1500 LABELS gpu ENVIRONMENT
    "SPARSEMORPH_DEVICE=llvmpipe;PYTHON=${Python3_EXECUTABLE}")
endif()
# Device profiles (docs/devices.md): lavapipe presented as other devices, each GPU suite that
# matters run under each: every method matches the reference or is refused by name, the goldens,
# batches, and Python's render. Label `profiles` (ctest -L profiles).
set(SPARSEMORPH_PROFILE_SUITES "DeviceProfiles.*:GpuTest.ACrowd*:GpuTest.EveryMethodMatches*:GpuTest.AutoNever*:GpuTest.TheProfiles*:Workloads/*:Goldens/*:Methods/*:GpuTest.EveryBatchMember*:GpuTest.BatchRecordsInOneView*:GpuTest.BatchMembersTakeMapped*:GpuTest.MorphsMadeTogether*:GpuTest.EverySamplePrimitive*:GpuTest.DenseComputeAndCpuMatchTheReference:GpuTest.SparseVertexMatchesTheReference")
foreach(profile vulkan-minimum nvidia-like amd-like intel-like apple-like mobile-like)
  add_test(NAME profile_${profile} COMMAND gpu_tests --gtest_filter=${SPARSEMORPH_PROFILE_SUITES})
  set_tests_properties(profile_${profile} PROPERTIES TIMEOUT 900 LABELS "gpu;profiles" ENVIRONMENT
    "${SPARSEMORPH_TEST_ENVIRONMENT};SPARSEMORPH_DEVICE=llvmpipe;SPARSEMORPH_DEVICE_PROFILE=${profile};SPARSEMORPH_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/profile-cache")
  if(TARGET sparsemorph_python)
    add_test(NAME profile_${profile}_python COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                                                    ${CMAKE_CURRENT_SOURCE_DIR}/python/test_sparsemorph.py -k render_equals)
    set_tests_properties(profile_${profile}_python PROPERTIES TIMEOUT 600 LABELS "gpu;profiles" ENVIRONMENT
      "SPARSEMORPH_DEVICE=llvmpipe;SPARSEMORPH_DEVICE_PROFILE=${profile};SPARSEMORPH_VALIDATION=1;PYTHONPATH=${SPARSEMORPH_PYTHON_DIR};SPARSEMORPH_MORPHRENDER=$<TARGET_FILE:morphrender>;SPARSEMORPH_SOURCE_DIR=${PROJECT_SOURCE_DIR};SPARSEMORPH_GLTF_SAMPLES=${PROJECT_SOURCE_DIR}/../shared/gltf-samples")
  endif()
endforeach()
# SwiftShader, Chromium's Vulkan driver (docs/devices.md): a second conformant driver, with no
# 64-bit integers, 4-wide subgroups, 256-byte alignments and the spec's minimum texel count. The
# GPU suite and the Python tests run on it under validation (label `swiftshader`, ctest -L swiftshader);
# absent where Chromium is not installed.
# The whole GPU suite (the goldens and the tools' tests in it) but the longest runs that measure
# rather than check (the cost model's calibration, morphbench's runs) and the two-driver test,
# which the plain run already makes on both: about 4 minutes there.
set(SPARSEMORPH_SWIFTSHADER_SUITES "*:-GpuTest.TheCostModelIsCalibratedOnceAndCached:Morphbench.*:GpuTest.DeltaSetLargerThanOneStorageBufferBinding:TwoDrivers.*")
if(EXISTS "${SPARSEMORPH_SWIFTSHADER_ICD}")
  add_test(NAME swiftshader_sparse COMMAND gpu_tests --gtest_filter=${SPARSEMORPH_SWIFTSHADER_SUITES})
  set_tests_properties(swiftshader_sparse PROPERTIES TIMEOUT 900 LABELS "gpu;swiftshader" ENVIRONMENT
    "${SPARSEMORPH_TEST_ENVIRONMENT};VK_ICD_FILENAMES=${SPARSEMORPH_SWIFTSHADER_ICD};SPARSEMORPH_DEVICE=swiftshader;SPARSEMORPH_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/swiftshader-cache")
  # The Python module's tests there too: its default method, renders against morphrender's bytes.
  if(TARGET sparsemorph_python)
    add_test(NAME swiftshader_python COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                                             ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties(swiftshader_python PROPERTIES TIMEOUT 900 LABELS "gpu;swiftshader" ENVIRONMENT
      "VK_ICD_FILENAMES=${SPARSEMORPH_SWIFTSHADER_ICD};SPARSEMORPH_DEVICE=swiftshader;SPARSEMORPH_VALIDATION=1;PYTHONPATH=${SPARSEMORPH_PYTHON_DIR};SPARSEMORPH_MORPHRENDER=$<TARGET_FILE:morphrender>;SPARSEMORPH_SOURCE_DIR=${PROJECT_SOURCE_DIR};SPARSEMORPH_GLTF_SAMPLES=${PROJECT_SOURCE_DIR}/../shared/gltf-samples${_morphbench_for_python};SPARSEMORPH_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/swiftshader-cache")
  endif()
endif()
# docs/ci.md's run-time package list against what the tools and the module link.
set(_runtime_binaries $<TARGET_FILE:morphrender>)
if(TARGET morphbench)
  list(APPEND _runtime_binaries $<TARGET_FILE:morphbench>)
endif()
if(TARGET sparsemorph_python)
  list(APPEND _runtime_binaries $<TARGET_FILE:sparsemorph_python>)
endif()
if(NOT SPARSEMORPH_SANITIZE)  # an instrumented binary links the sanitizers' runtimes too
  add_test(NAME runtime_packages COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/runtime_packages_test.sh ${PROJECT_SOURCE_DIR}
                                         ${_runtime_binaries})
endif()
# The README a newcomer reads: short, its example the file the install test builds, links that resolve.
add_test(NAME readme_and_docs COMMAND ${SPARSEMORPH_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/readme_test.py ${PROJECT_SOURCE_DIR})
# No source file over 500 lines, no function over 80 (docs/ARCHITECTURE.md, "Size").
add_test(NAME code_sizes COMMAND ${SPARSEMORPH_SYSTEM_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/check_sizes.py)
# The cost model and its calibration know methods only by their traits (MethodInfo::cost): a new
# method reaches auto through its own entry. Fails when either file spells a method's name.
add_test(NAME cost_model_names_no_method COMMAND bash -c
  "! grep -nE '\"(none|sparse|dense-compute|dense-attribute|cpu)\"' ${PROJECT_SOURCE_DIR}/engine/src/methods/cost_model.cpp ${PROJECT_SOURCE_DIR}/engine/src/render/cost_calibration.cpp")
if(SPARSEMORPH_SANITIZE)
  # Tools run straight by ctest get the leak suppressions from the environment.
  set_tests_properties(${tool_tests} PROPERTIES ENVIRONMENT
    "${SPARSEMORPH_TEST_ENVIRONMENT};SPARSEMORPH_DEVICE=llvmpipe;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
else()
  set_tests_properties(${tool_tests} PROPERTIES ENVIRONMENT "SPARSEMORPH_DEVICE=llvmpipe")
endif()

if(SPARSEMORPH_INSTALL AND NOT SPARSEMORPH_SANITIZE)
  add_test(NAME install_and_consume
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer_test.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(install_and_consume PROPERTIES TIMEOUT 300)
  # The core and scene parts alone: configured with every other package unfindable, installed,
  # consumed, and added as a subproject (tests/core_only_test.sh).
  add_test(NAME core_only_configure COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/core_only_test.sh)
  set_tests_properties(core_only_configure PROPERTIES TIMEOUT 900 ENVIRONMENT "SPARSEMORPH_DEVICE=llvmpipe")
endif()

add_custom_target(update_goldens
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/golden/update_goldens.sh ${PROJECT_BINARY_DIR}
  DEPENDS morphrender
  COMMENT "Re-rendering tests/golden/*.png (look at every change before committing)"
  VERBATIM)
