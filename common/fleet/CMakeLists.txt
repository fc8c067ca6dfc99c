shoal_cc_library(NAME fleet SRCS claim.cc)

shoal_cc_test(NAME fleet_test SRCS test/claim_test.cc DEPS shoal::fleet)
