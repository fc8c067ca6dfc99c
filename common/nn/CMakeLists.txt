shoal_cc_library(NAME nn
  SRCS network.cc network_file.cc
  DEPS shoal::base shoal::proto Eigen3::Eigen)

shoal_cc_test(NAME nn_test
  SRCS test/network_test.cc test/network_file_test.cc
  DEPS shoal::nn
  DEFINES SHOAL_NN_TESTDATA="${CMAKE_CURRENT_SOURCE_DIR}/test/data")
