shoal_cc_library(NAME evaluate SRCS evaluate.cc explore.cc ambiguity.cc teach.cc
  DEPS shoal::control shoal::memory shoal::sim)

shoal_cc_test(NAME evaluate_test
  SRCS test/evaluate_test.cc
  DEPS shoal::evaluate)
