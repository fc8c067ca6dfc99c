shoal_cc_library(NAME train
  SRCS sim_task.cc vector_lanes.cc sessions.cc
  DEPS shoal::formation shoal::ga shoal::control shoal::sim shoal::nn)

shoal_cc_test(NAME train_test
  SRCS test/sim_task_test.cc test/sessions_test.cc test/vector_lanes_test.cc
  DEPS shoal::train)
