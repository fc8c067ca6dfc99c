shoal_cc_library(NAME learn SRCS learn.cc reactive.cc principle_parts.cc cluster_graph.cc qlearning.cc sensor_prediction.cc onboard.cc registry.cc robot_model.cc
  DEPS shoal::ga shoal::nn shoal::memory shoal::control shoal::sim shoal::train)

shoal_cc_test(NAME learn_test
  SRCS test/learn_test.cc test/registry_test.cc
  DEPS shoal::learn shoal::evaluate shoal::control)
