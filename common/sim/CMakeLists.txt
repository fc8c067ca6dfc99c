shoal_cc_library(NAME sim
  SRCS world.cc autopilot.cc
  DEPS shoal::base)

shoal_cc_test(NAME sim_test
  SRCS test/world_test.cc test/autopilot_test.cc
  DEPS shoal::sim)
