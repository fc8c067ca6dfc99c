shoal_cc_library(NAME study SRCS study.cc observer_studies.cc
  DEPS shoal::learn shoal::evaluate shoal::train shoal::control shoal::observer shoal::acoustics shoal::formation)

shoal_cc_test(NAME study_test
  SRCS test/study_test.cc test/observer_studies_test.cc
  DEPS shoal::study)
