shoal_cc_library(NAME config
  SRCS config.cc
  DEPS shoal::proto shoal::sim shoal::train shoal::formation shoal::control shoal::evaluate shoal::learn shoal::anytime shoal::observer shoal::acoustics shoal::embedded_config)

shoal_cc_test(NAME config_test
  SRCS test/config_test.cc
  DEPS shoal::config)
