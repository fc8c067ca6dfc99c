# The one library that includes DDS headers (see transport.h).
set(srcs transport.cc memory_transport.cc)
set(deps Threads::Threads shoal::security)
if(SHOAL_HAVE_FASTDDS)
  list(APPEND srcs fastdds_transport.cc)
  list(APPEND deps shoal_idl_fastdds)
endif()
if(SHOAL_HAVE_CYCLONEDDS)
  list(APPEND srcs cyclonedds_transport.cc)
  list(APPEND deps shoal_idl_cyclonedds)
endif()
shoal_cc_library(NAME transport SRCS ${srcs} DEPS ${deps})
target_compile_definitions(shoal_transport PRIVATE
  SHOAL_DEFAULT_DDS="${SHOAL_DDS}"
  SHOAL_HAVE_FASTDDS=$<BOOL:${SHOAL_HAVE_FASTDDS}>
  SHOAL_HAVE_CYCLONEDDS=$<BOOL:${SHOAL_HAVE_CYCLONEDDS}>
  SHOAL_CYCLONE_SECURITY_DIR="$<$<BOOL:${SHOAL_CYCLONE_SECURITY_DIR}>:${SHOAL_CYCLONE_SECURITY_DIR}>")

shoal_cc_test(NAME transport_test
  SRCS test/transport_test.cc test/wire_test.cc
  DEPS shoal::transport shoal::base
  DEFINES SHOAL_IDL_FILE="${PROJECT_SOURCE_DIR}/idl/shoal.idl")
