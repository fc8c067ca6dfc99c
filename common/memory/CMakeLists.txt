shoal_cc_library(NAME memory SRCS recent_memory.cc)

shoal_cc_test(NAME memory_test
  SRCS test/recent_memory_test.cc
  DEPS shoal::memory)
