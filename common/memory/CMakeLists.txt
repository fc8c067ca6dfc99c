shoal_cc_library(NAME memory SRCS recent_memory.cc memory_ops.cc memory_file.cc
  DEPS shoal::base shoal::proto)

shoal_cc_test(NAME memory_test
  SRCS test/recent_memory_test.cc test/memory_ops_test.cc test/memory_file_test.cc
  DEPS shoal::memory)
