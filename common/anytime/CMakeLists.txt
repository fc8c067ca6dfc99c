shoal_cc_library(NAME anytime SRCS deliberator.cc
  DEPS shoal::base)

shoal_cc_test(NAME anytime_test
  SRCS test/deliberator_test.cc
  DEPS shoal::anytime)
