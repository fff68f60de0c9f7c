# Benchmarks: programs that measure the real code on generated clips and write docs/benchmarks.md.
add_library(weft_bench_support STATIC BenchReport.cpp BenchClips.cpp)
target_link_libraries(weft_bench_support PUBLIC weft_core)
target_compile_options(weft_bench_support PRIVATE ${WEFT_WARNINGS})
foreach(name baselines fit render shading real normals speed solver occluders masks retexture paper long)
  add_executable(weft-bench-${name} weft-bench-${name}.cpp)
  target_link_libraries(weft-bench-${name} PRIVATE weft_bench_support weft_cli)
  target_compile_options(weft-bench-${name} PRIVATE ${WEFT_WARNINGS})
endforeach()
target_link_libraries(weft-bench-shading PRIVATE ${OpenCV_LIBS})  # blurs the normals it degrades
target_link_libraries(weft-bench-normals PRIVATE ${OpenCV_LIBS})  # inflates silhouettes
target_link_libraries(weft-bench-masks PRIVATE ${OpenCV_LIBS})  # scores edges
target_link_libraries(weft-bench-real PRIVATE ${OpenCV_LIBS})  # paints an arm over the video
target_compile_definitions(weft-bench-real PRIVATE WEFT_RESOURCES="${CMAKE_SOURCE_DIR}/resources")
target_compile_definitions(weft-bench-retexture PRIVATE WEFT_TEXTURE_SHELF="${CMAKE_SOURCE_DIR}/resources/textures")
if(WEFT_BUILD_GUI)
  add_executable(weft-bench-gui weft-bench-gui.cpp)
  target_link_libraries(weft-bench-gui PRIVATE weft_bench_support weft_cli weft_ui)
  target_compile_options(weft-bench-gui PRIVATE ${WEFT_WARNINGS})
  target_compile_definitions(weft-bench-gui PRIVATE WEFT_DEFAULT_CLIP="${CMAKE_SOURCE_DIR}/resources/clips/default")
endif()
