shoal_cc_library(NAME control
  SRCS classic_logic.cc network_controller.cc behavior.cc explorers.cc make_controller.cc
  DEPS shoal::sim shoal::nn)

shoal_cc_test(NAME control_test
  SRCS test/classic_logic_test.cc test/network_controller_test.cc test/behavior_test.cc test/explorers_test.cc
  DEPS shoal::control)
