# mocapi-bench-dsp: Google Benchmark timings of the per-frame detection stages
# (classify, morphology, labelling) and of the whole Detector::detect call.
# Host only: skipped when cross-compiling or when Google Benchmark (Debian
# libbenchmark-dev) is not installed.
if(NOT MOCAPI_BUILD_BENCHMARKS OR CMAKE_CROSSCOMPILING)
  return()
endif()
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "tools/bench_dsp: Google Benchmark not found (apt install libbenchmark-dev); mocapi-bench-dsp skipped")
  return()
endif()
add_executable(mocapi-bench-dsp bench_dsp.cpp)
target_link_libraries(mocapi-bench-dsp PRIVATE mocapi_dsp benchmark::benchmark mocapi_warnings)
