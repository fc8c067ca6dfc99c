shoal_cc_library(NAME formation
  SRCS formation.cc
  DEPS shoal::control shoal::sim)

shoal_cc_test(NAME formation_test
  SRCS test/formation_test.cc
  DEPS shoal::formation)
