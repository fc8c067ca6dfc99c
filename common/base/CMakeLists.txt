shoal_cc_library(NAME base
  SRCS atomic_file.cc parallel.cc utc.cc text.cc
  DEPS Threads::Threads)

shoal_cc_test(NAME base_test
  SRCS test/rng_test.cc test/atomic_file_test.cc test/parallel_test.cc test/arith_test.cc
  DEPS shoal::base)
