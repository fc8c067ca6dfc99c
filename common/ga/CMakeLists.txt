shoal_cc_library(NAME ga
  SRCS elite_ga.cc
  DEPS shoal::base)

shoal_cc_test(NAME ga_test
  SRCS test/elite_ga_test.cc
  DEPS shoal::ga)
