# shoal-micro-bench: Google Benchmark of the inner loops (not a test: it
# prints figures). Run build/shoal-micro-bench [--benchmark_filter=World].
add_executable(shoal-micro-bench micro_bench.cc)
target_compile_options(shoal-micro-bench PRIVATE ${SHOAL_WARNINGS})
target_link_libraries(shoal-micro-bench PRIVATE shoal::train shoal::learn shoal::evaluate shoal::acoustics shoal::sim
  benchmark::benchmark)
set_target_properties(shoal-micro-bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
