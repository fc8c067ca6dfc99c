shoal_cc_library(NAME observer SRCS graph_observer.cc observe.cc on_robot.cc
  DEPS shoal::learn shoal::memory shoal::anytime shoal::formation shoal::control)

shoal_cc_test(NAME observer_test
  SRCS test/graph_observer_test.cc test/observe_test.cc
  DEPS shoal::observer shoal::evaluate)
