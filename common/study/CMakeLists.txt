shoal_cc_library(NAME study SRCS study.cc
  DEPS shoal::learn shoal::evaluate shoal::train shoal::control)

shoal_cc_test(NAME study_test
  SRCS test/study_test.cc
  DEPS shoal::study)
