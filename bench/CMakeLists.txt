# Benchmarks: programs that measure the real code on generated clips and write docs/benchmarks.md.
add_executable(weft-bench-baselines SyntheticBaselines.cpp BenchReport.cpp)
target_link_libraries(weft-bench-baselines PRIVATE weft_core)
target_compile_options(weft-bench-baselines PRIVATE ${WEFT_WARNINGS})
add_executable(weft-bench-fit FitBenchmark.cpp BenchReport.cpp)
target_link_libraries(weft-bench-fit PRIVATE weft_core)
target_compile_options(weft-bench-fit PRIVATE ${WEFT_WARNINGS})
