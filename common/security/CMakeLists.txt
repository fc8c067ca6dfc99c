# Keystore checks for DDS-Security (keystore.h); OpenSSL, no DDS.
find_package(OpenSSL REQUIRED)
shoal_cc_library(NAME security SRCS keystore.cc DEPS OpenSSL::Crypto)

shoal_cc_test(NAME security_test
  SRCS test/keystore_test.cc
  DEPS shoal::security
  DEFINES SHOAL_MAKE_CERTS="${PROJECT_SOURCE_DIR}/tools/make-certs")
