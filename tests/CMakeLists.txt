find_package(GTest REQUIRED)
include(GoogleTest)

# Small data the tests make themselves (no test depends on files outside tests/ and ../shared/).
add_library(weft_test_support STATIC support/FoldClip.cpp support/TempDir.cpp)
target_include_directories(weft_test_support PUBLIC support)
target_link_libraries(weft_test_support PUBLIC weft_core)

# Writes the bundled default clip (resources/clips/default) and any fold clip a developer wants.
add_executable(weft-make-fold-clip tools/make_fold_clip.cpp)
target_link_libraries(weft-make-fold-clip PRIVATE weft_test_support)

add_executable(weft_core_tests
  core/common/AtomicFileTest.cpp
  core/common/DeviceTest.cpp
  core/common/ProgressTest.cpp
  core/io/ImageIOTest.cpp
  core/io/FlowIOTest.cpp
  core/io/SequencePatternTest.cpp
  core/io/VideoTest.cpp
  core/io/DensePoseTest.cpp
  core/color/ColorConfigTest.cpp
  core/clip/ClipSettingsTest.cpp
  core/clip/ClipTest.cpp
  core/clip/PreviewJobTest.cpp
  core/synth/SynthJobTest.cpp
  core/eval/EvaluatorTest.cpp)
target_link_libraries(weft_core_tests PRIVATE weft_test_support GTest::gtest_main ${OpenCV_LIBS})
target_compile_options(weft_core_tests PRIVATE ${WEFT_WARNINGS})
target_compile_definitions(weft_core_tests PRIVATE
  WEFT_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data"
  WEFT_DEFAULT_CLIP="${CMAKE_SOURCE_DIR}/resources/clips/default")
if(WEFT_SANITIZE)
  target_sources(weft_core_tests PRIVATE sanitizer/SanitizerDefaults.cpp)
endif()
gtest_discover_tests(weft_core_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS core)

# The command line, as a user runs it.
set(CLI $<TARGET_FILE:weft-cli>)
add_test(NAME cli.help COMMAND ${CLI} --help)
set_tests_properties(cli.help PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "info CLIP.*preview CLIP.*colorspaces.*version")
add_test(NAME cli.unknown_command COMMAND ${CLI} frobnicate)
set_tests_properties(cli.unknown_command PROPERTIES LABELS cli WILL_FAIL TRUE)
add_test(NAME cli.info_default_clip COMMAND ${CLI} info ${CMAKE_SOURCE_DIR}/resources/clips/default)
set_tests_properties(cli.info_default_clip PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "frames: 24 at 128x128.*masks/: 24 of 24.*no problems found")
add_test(NAME cli.info_missing_clip COMMAND ${CLI} info ${CMAKE_BINARY_DIR}/no-such-clip)
set_tests_properties(cli.info_missing_clip PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "no-such-clip: not a clip folder")

if(WEFT_BUILD_GUI)
  add_executable(weft_ui_tests ui/MainWindowTest.cpp)
  target_link_libraries(weft_ui_tests PRIVATE weft_ui weft_test_support Qt6::Test)
  target_compile_options(weft_ui_tests PRIVATE ${WEFT_WARNINGS})
  add_test(NAME ui.main_window COMMAND weft_ui_tests)
  set_tests_properties(ui.main_window PROPERTIES LABELS ui ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
endif()
