# Recorded sessions (shoal record / replay): no DDS here, the samples only.
shoal_cc_library(NAME record SRCS samples.cc recording.cc DEPS shoal::proto shoal::transport shoal::base)

shoal_cc_test(NAME record_test SRCS test/record_test.cc DEPS shoal::record shoal::base
  DEFINES SHOAL_IDL_FILE="${PROJECT_SOURCE_DIR}/idl/shoal.idl")
