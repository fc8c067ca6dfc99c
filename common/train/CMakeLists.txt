shoal_cc_library(NAME train
  SRCS sim_task.cc sessions.cc
  DEPS shoal::formation shoal::ga shoal::control shoal::sim shoal::nn)

shoal_cc_test(NAME train_test
  SRCS test/sim_task_test.cc test/sessions_test.cc
  DEPS shoal::train)
