# The interface definitions, generated at build time: Protobuf for what is
# stored (networks, scenarios, memories: idl/proto/shoal/*.proto) and DDS
# IDL for what goes on the wire (shoal.idl).
#
# Everything generated goes under build/gen/, included as SYSTEM from there
# ("idl/proto/shoal/config.pb.h", "idl/fastdds/shoal.h"): the project's
# warnings hold for its own code, not for the generators'.
set(SHOAL_GEN ${PROJECT_BINARY_DIR}/gen)
add_library(shoal_proto proto/shoal/network.proto proto/shoal/config.proto proto/shoal/memory.proto
  proto/shoal/farm.proto proto/shoal/samples.proto proto/shoal/recording.proto)
add_library(shoal::proto ALIAS shoal_proto)
protobuf_generate(TARGET shoal_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${SHOAL_GEN}/idl)
# The generated sources include each other as "proto/shoal/x.pb.h".
target_include_directories(shoal_proto SYSTEM PUBLIC ${SHOAL_GEN} ${SHOAL_GEN}/idl)
target_link_libraries(shoal_proto PUBLIC protobuf::libprotobuf)
shoal_declare_layer(shoal_proto idl/proto)

# idl/shoal.idl -> one generated library per DDS vendor, at build time.
# Outputs go to separate folders: both generators write a shoal.h.
set(SHOAL_IDL ${CMAKE_CURRENT_SOURCE_DIR}/shoal.idl)

if(SHOAL_HAVE_FASTDDS)
  set(out ${SHOAL_GEN}/idl/fastdds)
  set(gen ${out}/shoal.cxx ${out}/shoal.h ${out}/shoalPubSubTypes.cxx ${out}/shoalPubSubTypes.h
)
  add_custom_command(OUTPUT ${gen}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${out}
    COMMAND ${FASTDDSGEN} -cs -replace -d ${out} ${SHOAL_IDL} > ${out}/fastddsgen.log
    DEPENDS ${SHOAL_IDL}
    COMMENT "fastddsgen idl/shoal.idl")
  add_library(shoal_idl_fastdds STATIC ${out}/shoal.cxx ${out}/shoalPubSubTypes.cxx)
  target_include_directories(shoal_idl_fastdds SYSTEM PUBLIC ${SHOAL_GEN})
  target_link_libraries(shoal_idl_fastdds PUBLIC fastrtps fastcdr)
  shoal_declare_layer(shoal_idl_fastdds idl/fastdds)
endif()

if(SHOAL_HAVE_CYCLONEDDS)
  set(out ${SHOAL_GEN}/idl/cyclonedds)
  # -t: no type information in the descriptors; types match by name, as
  # Fast DDS's do (it sends none either, see common/transport).
  add_custom_command(OUTPUT ${out}/shoal.c ${out}/shoal.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${out}
    COMMAND ${IDLC} -t -Wno-implicit-extensibility -o ${out} ${SHOAL_IDL}
    DEPENDS ${SHOAL_IDL}
    COMMENT "idlc idl/shoal.idl")
  add_library(shoal_idl_cyclonedds STATIC ${out}/shoal.c)
  target_include_directories(shoal_idl_cyclonedds SYSTEM PUBLIC ${SHOAL_GEN})
  target_link_libraries(shoal_idl_cyclonedds PUBLIC CycloneDDS::ddsc)
  shoal_declare_layer(shoal_idl_cyclonedds idl/cyclonedds)
endif()
