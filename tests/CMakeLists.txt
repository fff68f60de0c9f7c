find_package(GTest REQUIRED)
include(GoogleTest)

# Small data the tests make themselves (no test depends on files outside tests/ and ../shared/).
add_library(weft_test_support STATIC support/FoldClip.cpp support/SynthClip.cpp support/TempDir.cpp
            support/TinyModels.cpp)
target_include_directories(weft_test_support PUBLIC support)
target_include_directories(weft_test_support SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
target_link_libraries(weft_test_support PUBLIC weft_core PRIVATE ${TORCH_LIBRARIES})

# The crash test's victim: writes a project over and over until killed.
add_executable(weft_project_writer support/ProjectWriter.cpp)
target_link_libraries(weft_project_writer PRIVATE weft_core)

add_executable(weft_core_tests
  core/common/AtomicFileTest.cpp
  core/common/DeviceTest.cpp
  core/common/ProgressTest.cpp
  core/common/ProcessTest.cpp
  core/common/InpaintTest.cpp
  core/common/ParallelTest.cpp
  core/common/SettingsJsonTest.cpp
  core/common/BadInputTest.cpp
  core/common/FaultTest.cpp
  core/common/KillTest.cpp
  core/io/ImageIOTest.cpp
  core/io/FlowIOTest.cpp
  core/io/SequencePatternTest.cpp
  core/io/VideoTest.cpp
  core/io/DensePoseTest.cpp
  core/color/ColorConfigTest.cpp
  core/clip/ClipSettingsTest.cpp
  core/clip/ClipTest.cpp
  core/clip/LayerOverlayTest.cpp
  core/synth/SynthJobTest.cpp
  core/eval/EvaluatorTest.cpp
  core/uvfit/LossesTest.cpp
  core/uvfit/UvNetworkTest.cpp
  core/uvfit/TrainerTest.cpp
  core/uvfit/LocalGlobalTest.cpp
  core/uvfit/HoldoutTest.cpp
  core/uvfit/FoldTest.cpp
  core/retexture/RetextureTest.cpp
  core/retexture/ColouredLightTest.cpp
  core/retexture/PlateMatchTest.cpp
  core/retexture/StudioConfigTest.cpp
  core/ingest/IngestTest.cpp
  core/ingest/ModelTest.cpp
  core/project/ProjectTest.cpp)
target_link_libraries(weft_core_tests PRIVATE weft_test_support GTest::gtest_main ${OpenCV_LIBS})
target_compile_options(weft_core_tests PRIVATE ${WEFT_WARNINGS})
target_compile_definitions(weft_core_tests PRIVATE
  WEFT_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data"
  WEFT_DEFAULT_CLIP="${CMAKE_SOURCE_DIR}/resources/clips/default"
  WEFT_TEXTURE_SHELF="${CMAKE_SOURCE_DIR}/resources/textures"
  WEFT_TEST_SUPPORT="${CMAKE_CURRENT_SOURCE_DIR}/support"
  WEFT_CLI_PATH="$<TARGET_FILE:weft-cli>"
  WEFT_PROJECT_WRITER="$<TARGET_FILE:weft_project_writer>")
target_include_directories(weft_core_tests SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
target_link_libraries(weft_core_tests PRIVATE ${TORCH_LIBRARIES} Eigen3::Eigen)
add_dependencies(weft_core_tests weft-cli weft_project_writer)
if(WEFT_SANITIZE)
  target_sources(weft_core_tests PRIVATE sanitizer/SanitizerDefaults.cpp)
endif()
gtest_discover_tests(weft_core_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS core)
if(WEFT_FUZZ)
  add_subdirectory(fuzz)
endif()

# Formatting as a habit: every C++ file as .clang-format says.
add_test(NAME format COMMAND ${CMAKE_SOURCE_DIR}/scripts/check-format.sh)
set_tests_properties(format PROPERTIES LABELS format)

# The command line, as a user runs it.
set(CLI $<TARGET_FILE:weft-cli>)
add_test(NAME cli.help COMMAND ${CLI} --help)
set_tests_properties(cli.help PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "info CLIP.*preview CLIP.*colorspaces.*version")
# The README's command reference is the command table's (scripts/cli-reference.sh rewrites it).
add_test(NAME cli.readme_reference COMMAND ${CMAKE_SOURCE_DIR}/scripts/cli-reference.sh ${CLI} --check)
set_tests_properties(cli.readme_reference PROPERTIES LABELS cli)
add_test(NAME cli.unknown_command COMMAND ${CLI} frobnicate)
set_tests_properties(cli.unknown_command PROPERTIES LABELS cli WILL_FAIL TRUE)
# Usage mistakes (a missing argument, an option's bad value) end with status 2, errors in the input
# with 1, as the help says.
add_test(NAME cli.usage_mistakes_exit_2 COMMAND sh -c
  "\"$0\" fit; [ $? -eq 2 ] || exit 1; \"$0\" fit \"$1\" --iters 1.5 --out o; [ $? -eq 2 ] || exit 1; \"$0\" render \"$1\" --out o.mp4; [ $? -eq 2 ] || exit 1; \"$0\" info /nonexistent-clip; [ $? -eq 1 ]"
  ${CLI} ${CMAKE_SOURCE_DIR}/resources/clips/default)
set_tests_properties(cli.usage_mistakes_exit_2 PROPERTIES LABELS cli)
add_test(NAME cli.info_default_clip COMMAND ${CLI} info ${CMAKE_SOURCE_DIR}/resources/clips/default)
set_tests_properties(cli.info_default_clip PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "frames: 8 at 256x256.*masks/: 8 of 8.*no problems found")
# Generate, score, compare: the synthetic benchmark from the command line, on a tiny clip.
add_test(NAME cli.synth COMMAND ${CLI} synth --preset sheet --frames 2 --size 64 --out ${CMAKE_CURRENT_BINARY_DIR}/cli-sheet)
set_tests_properties(cli.synth PROPERTIES LABELS cli FIXTURES_SETUP cli_sheet
  PASS_REGULAR_EXPRESSION "mean strain.*tilted.*mean flow.*occluded")
add_test(NAME cli.synth_occluder COMMAND ${CLI} synth --preset sheet --frames 2 --size 64 --occluder hand --occluder-share 1 --out ${CMAKE_CURRENT_BINARY_DIR}/cli-sheet-hand)
set_tests_properties(cli.synth_occluder PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "hand in front +2 frames, hiding [0-9.]+% of the garment")
add_test(NAME cli.baseline COMMAND ${CLI} baseline ${CMAKE_CURRENT_BINARY_DIR}/cli-sheet --method identity --out ${CMAKE_CURRENT_BINARY_DIR}/cli-identity)
set_tests_properties(cli.baseline PROPERTIES LABELS cli FIXTURES_REQUIRED cli_sheet FIXTURES_SETUP cli_identity)
add_test(NAME cli.eval COMMAND ${CLI} eval ${CMAKE_CURRENT_BINARY_DIR}/cli-identity --gt ${CMAKE_CURRENT_BINARY_DIR}/cli-sheet --json ${CMAKE_CURRENT_BINARY_DIR}/cli-identity/scores.json)
set_tests_properties(cli.eval PROPERTIES LABELS cli FIXTURES_REQUIRED "cli_sheet;cli_identity"
  PASS_REGULAR_EXPRESSION "cli-sheet . cli-identity . [0-9.]+ [+]- [0-9.]+.*AP")
# The re-texture's answer under a coloured light, and its own score against itself.
add_test(NAME cli.synth_answer COMMAND ${CLI} synth --preset sheet --frames 2 --size 64 --light coloured
  --answer-texture ${CMAKE_SOURCE_DIR}/resources/textures/checks.png --out ${CMAKE_CURRENT_BINARY_DIR}/cli-sheet-pink)
set_tests_properties(cli.synth_answer PROPERTIES LABELS cli FIXTURES_SETUP cli_sheet_pink)
add_test(NAME cli.eval_retextured COMMAND ${CLI} eval ${CMAKE_CURRENT_BINARY_DIR}/cli-identity
  --gt ${CMAKE_CURRENT_BINARY_DIR}/cli-sheet-pink --retextured ${CMAKE_CURRENT_BINARY_DIR}/cli-sheet-pink/gt/answer)
set_tests_properties(cli.eval_retextured PROPERTIES LABELS cli FIXTURES_REQUIRED "cli_sheet_pink;cli_identity"
  PASS_REGULAR_EXPRESSION "re-texture against gt/answer: mean error 0.0000 .*SSIM 1.0000")
add_test(NAME cli.eval_without_truth COMMAND ${CLI} eval ${CMAKE_CURRENT_BINARY_DIR}/cli-identity --gt ${CMAKE_SOURCE_DIR}/tests)
set_tests_properties(cli.eval_without_truth PROPERTIES LABELS cli WILL_FAIL TRUE)
add_test(NAME cli.fit COMMAND ${CLI} fit ${CMAKE_CURRENT_BINARY_DIR}/cli-sheet --preset preview --iters 20 --out ${CMAKE_CURRENT_BINARY_DIR}/cli-fit)
set_tests_properties(cli.fit PROPERTIES LABELS cli FIXTURES_REQUIRED cli_sheet PASS_REGULAR_EXPRESSION "100.0%  wrote .*cli-fit")
add_test(NAME cli.fit_unknown_device COMMAND ${CLI} fit ${CMAKE_CURRENT_BINARY_DIR}/cli-sheet --device cuda:9 --out ${CMAKE_CURRENT_BINARY_DIR}/cli-fit-bad)
set_tests_properties(cli.fit_unknown_device PROPERTIES LABELS cli FIXTURES_REQUIRED cli_sheet
  PASS_REGULAR_EXPRESSION "'cuda:9' is not available")
add_test(NAME cli.models_list COMMAND ${CLI} models list)
set_tests_properties(cli.models_list PROPERTIES LABELS cli ENVIRONMENT "WEFT_MODELS=${CMAKE_CURRENT_BINARY_DIR}/no-models"
  PASS_REGULAR_EXPRESSION "david-normals: DAViD surface normals.*licence: MIT.*sapiens-seg.*non-commercial.*installed in .*no-models: none")
add_test(NAME cli.estimate_needs_a_model COMMAND ${CLI} estimate ${CMAKE_SOURCE_DIR}/resources/clips/default)
set_tests_properties(cli.estimate_needs_a_model PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION "estimate needs a model")
# Option values that are mistakes, not values to round, wrap or render black.
add_test(NAME cli.iters_must_be_whole COMMAND ${CLI} fit ${CMAKE_SOURCE_DIR}/resources/clips/default --iters 1.5 --out ${CMAKE_CURRENT_BINARY_DIR}/cli-no-fit)
set_tests_properties(cli.iters_must_be_whole PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION "--iters needs a whole number from 0 to")
add_test(NAME cli.start_in_range COMMAND ${CLI} preview ${CMAKE_SOURCE_DIR}/resources/clips/default --start 2147483645 --out "${CMAKE_CURRENT_BINARY_DIR}/p/f.####.png")
set_tests_properties(cli.start_in_range PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION "--start needs a whole number from 0 to 99999999")
add_test(NAME cli.rotate_finite COMMAND ${CLI} render ${CMAKE_SOURCE_DIR}/resources/clips/default --uv nowhere --texture x.png --rotate nan --out out.mp4)
set_tests_properties(cli.rotate_finite PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION "--rotate needs a finite number")
add_test(NAME cli.frames_reversed COMMAND ${CLI} preview ${CMAKE_SOURCE_DIR}/resources/clips/default --frames 9-2 --out "${CMAKE_CURRENT_BINARY_DIR}/p/f.####.png")
set_tests_properties(cli.frames_reversed PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION "--frames 9-2 is reversed")
add_test(NAME cli.info_missing_clip COMMAND ${CLI} info ${CMAKE_BINARY_DIR}/no-such-clip)
set_tests_properties(cli.info_missing_clip PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "no-such-clip: not a clip folder")

if(WEFT_BUILD_GUI)
  # A QtTest program over the real widgets, with the shelf, the bundled clip and weft-cli at hand.
  function(weft_ui_test target source)
    add_executable(${target} ${source})
    target_link_libraries(${target} PRIVATE weft_ui weft_test_support Qt6::Test)
    set_target_properties(${target} PROPERTIES AUTOMOC ON)
    target_compile_options(${target} PRIVATE ${WEFT_WARNINGS})
    target_compile_definitions(${target} PRIVATE WEFT_TEXTURE_SHELF="${CMAKE_SOURCE_DIR}/resources/textures"
                               WEFT_DEFAULT_CLIP="${CMAKE_SOURCE_DIR}/resources/clips/default"
                               WEFT_CLI_PATH="$<TARGET_FILE:weft-cli>")
    add_dependencies(${target} weft-cli)
  endfunction()
  weft_ui_test(weft_ui_tests ui/MainWindowTest.cpp)
  add_test(NAME ui.main_window COMMAND weft_ui_tests)
  weft_ui_test(weft_ui_project_tests ui/ProjectWindowTest.cpp)
  add_test(NAME ui.project_window COMMAND weft_ui_project_tests)
  weft_ui_test(weft_ui_session_tests ui/SessionTest.cpp)
  add_test(NAME ui.session COMMAND weft_ui_session_tests)
  # The GPU preview against the CPU render, under Xvfb with Mesa's OpenGL (the offscreen platform has none).
  weft_ui_test(weft_gpu_preview_tests ui/GpuPreviewTest.cpp)
  add_test(NAME ui.gpu_preview COMMAND xvfb-run -a -s "-screen 0 640x480x24" $<TARGET_FILE:weft_gpu_preview_tests>)
  set_tests_properties(ui.gpu_preview PROPERTIES LABELS ui ENVIRONMENT "LIBGL_ALWAYS_SOFTWARE=1")
  # The shelf's drag as a real QDrag, which only a window system carries (Xvfb, the xcb platform).
  weft_ui_test(weft_ui_shelf_drag_tests ui/ShelfDragTest.cpp)
  add_test(NAME ui.shelf_drag COMMAND xvfb-run -a -s "-screen 0 1600x1000x24" $<TARGET_FILE:weft_ui_shelf_drag_tests>)
  set_tests_properties(ui.shelf_drag PROPERTIES LABELS ui ENVIRONMENT "QT_QPA_PLATFORM=xcb;LIBGL_ALWAYS_SOFTWARE=1")
  # The walkthrough (scripts/walkthrough.sh, under Xvfb): the whole job through the window, then a
  # fresh start opens the saved project and must export the same frames.
  add_executable(weft_walkthrough ui/Walkthrough.cpp)
  target_link_libraries(weft_walkthrough PRIVATE weft_ui)
  target_compile_definitions(weft_walkthrough PRIVATE WEFT_TEXTURE_SHELF="${CMAKE_SOURCE_DIR}/resources/textures"
                             WEFT_DEFAULT_CLIP="${CMAKE_SOURCE_DIR}/resources/clips/default")
  add_test(NAME ui.walkthrough COMMAND ${CMAKE_SOURCE_DIR}/scripts/walkthrough.sh ${CMAKE_BINARY_DIR}/walkthrough)
  set_tests_properties(ui.walkthrough PROPERTIES LABELS ui TIMEOUT 900
                       ENVIRONMENT "WEFT_BIN=$<TARGET_FILE_DIR:weft_walkthrough>;TMPDIR=${CMAKE_BINARY_DIR}"
                       PASS_REGULAR_EXPRESSION "exports the same [0-9]+ frames")
  set_tests_properties(ui.main_window ui.project_window ui.session PROPERTIES LABELS ui ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
endif()
add_test(NAME cli.render_needs_a_texture COMMAND ${CLI} render ${CMAKE_SOURCE_DIR}/resources/clips/default
         --uv nowhere --out out.mp4)
set_tests_properties(cli.render_needs_a_texture PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION "render needs --texture")
add_test(NAME cli.preview_uv_grid_needs_a_result COMMAND ${CLI} preview ${CMAKE_SOURCE_DIR}/resources/clips/default
         --layer uv-grid --out grid.mp4)
set_tests_properties(cli.preview_uv_grid_needs_a_result PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION "needs a fit result")

# A real one-node Slurm started by the test: the farm's chunked render is the one-machine render.
add_test(NAME farm.slurm COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/farm/slurm_render.sh ${CLI}
         ${CMAKE_SOURCE_DIR}/resources/clips/default ${CMAKE_SOURCE_DIR}/resources/textures/checks.png)
set_tests_properties(farm.slurm PROPERTIES LABELS farm TIMEOUT 600 SKIP_RETURN_CODE 77)

# The install and the .deb (cmake --install into a temporary prefix, cpack -G DEB, dpkg-deb --info).
if(WEFT_BUILD_GUI)
  add_test(NAME packaging.install_and_deb
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/packaging/install_and_package.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(packaging.install_and_deb PROPERTIES LABELS packaging TIMEOUT 600
                       PASS_REGULAR_EXPRESSION "install and package: ok")
endif()
