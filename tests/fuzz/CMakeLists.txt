# libFuzzer targets, one per loader (WEFT_FUZZ=ON, clang). scripts/sanitize.sh runs each for a
# fixed time from its seeds in corpus/NAME/; the ctest fuzz.NAME runs each once over its seeds and
# the inputs that once crashed it, kept in regressions/NAME/.
add_library(weft_fuzz_input STATIC FuzzInput.cpp)
target_link_libraries(weft_fuzz_input PUBLIC weft_common)

add_custom_target(fuzz_targets)
function(weft_fuzz_target name source)
  # The sanitizers' defaults in each program: from a library, nothing would pull them in.
  add_executable(fuzz_${name} ${source} ../sanitizer/SanitizerDefaults.cpp)
  target_link_libraries(fuzz_${name} PRIVATE weft_fuzz_input ${ARGN})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_compile_options(fuzz_${name} PRIVATE ${WEFT_WARNINGS})
  add_dependencies(fuzz_targets fuzz_${name})
  set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  endif()
  add_test(NAME fuzz.${name} COMMAND fuzz_${name} -runs=0 ${inputs})
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz)
endfunction()

foreach(format png exr tiff)
  weft_fuzz_target(${format} FuzzImage.cpp weft_io)
  target_compile_definitions(fuzz_${format} PRIVATE WEFT_FUZZ_EXTENSION=".${format}")
endforeach()
weft_fuzz_target(flo FuzzFlow.cpp weft_io)
weft_fuzz_target(densepose FuzzDensePose.cpp weft_io)
weft_fuzz_target(video_probe FuzzVideoProbe.cpp weft_io)
weft_fuzz_target(clip FuzzClip.cpp weft_clip)
weft_fuzz_target(label_map FuzzLabelMap.cpp weft_ingest)
weft_fuzz_target(settings FuzzSettings.cpp weft_ingest weft_synth weft_uvfit weft_retexture)
weft_fuzz_target(project FuzzProject.cpp weft_project)
