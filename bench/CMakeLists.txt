# Benchmarks are plain executables, not tests: run them by hand (Release build) and record the
# figures in docs/benchmarks.md.
add_executable(bench_features bench_features.cpp)
target_link_libraries(bench_features PRIVATE orate::audio PkgConfig::SNDFILE benchmark::benchmark)
orate_apply_warnings(bench_features)
