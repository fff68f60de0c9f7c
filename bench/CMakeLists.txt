# Benchmarks: programs that measure the real code on generated clips and write docs/benchmarks.md.
add_library(weft_bench_support STATIC BenchReport.cpp BenchClips.cpp)
target_link_libraries(weft_bench_support PUBLIC weft_core)
target_compile_options(weft_bench_support PRIVATE ${WEFT_WARNINGS})
foreach(name baselines fit render shading real normals)
  set(source_baselines SyntheticBaselines.cpp)
  set(source_fit FitBenchmark.cpp)
  set(source_render RenderBenchmark.cpp)
  set(source_shading ShadingBenchmark.cpp)
  set(source_real RealPhotoCheck.cpp)
  set(source_normals NormalsFallback.cpp)
  add_executable(weft-bench-${name} ${source_${name}})
  target_link_libraries(weft-bench-${name} PRIVATE weft_bench_support)
  target_compile_options(weft-bench-${name} PRIVATE ${WEFT_WARNINGS})
endforeach()
target_link_libraries(weft-bench-shading PRIVATE ${OpenCV_LIBS})  # blurs the normals it degrades
target_link_libraries(weft-bench-normals PRIVATE ${OpenCV_LIBS})  # inflates silhouettes
target_compile_definitions(weft-bench-real PRIVATE WEFT_RESOURCES="${CMAKE_SOURCE_DIR}/resources")
