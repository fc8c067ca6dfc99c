shoal_cc_library(NAME farm SRCS spool.cc ownership.cc job.cc
  DEPS shoal::learn shoal::train shoal::memory shoal::nn shoal::proto shoal::base)

shoal_cc_test(NAME farm_test
  SRCS test/spool_test.cc test/ownership_test.cc test/job_test.cc
  DEPS shoal::farm shoal::evaluate)
