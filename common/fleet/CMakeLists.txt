shoal_cc_library(NAME fleet SRCS claim.cc history.cc DEPS nlohmann_json::nlohmann_json)

shoal_cc_test(NAME fleet_test SRCS test/claim_test.cc test/history_test.cc DEPS shoal::fleet)
