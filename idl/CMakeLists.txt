# idl/shoal.idl -> one generated library per DDS vendor, at build time.
# Outputs go to separate folders: both generators write a shoal.h.
set(SHOAL_IDL ${CMAKE_CURRENT_SOURCE_DIR}/shoal.idl)

if(SHOAL_HAVE_FASTDDS)
  set(out ${PROJECT_BINARY_DIR}/idl/fastdds)
  set(gen ${out}/shoal.cxx ${out}/shoal.h ${out}/shoalPubSubTypes.cxx ${out}/shoalPubSubTypes.h
)
  add_custom_command(OUTPUT ${gen}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${out}
    COMMAND ${FASTDDSGEN} -cs -replace -d ${out} ${SHOAL_IDL} > ${out}/fastddsgen.log
    DEPENDS ${SHOAL_IDL}
    COMMENT "fastddsgen idl/shoal.idl")
  add_library(shoal_idl_fastdds STATIC ${out}/shoal.cxx ${out}/shoalPubSubTypes.cxx)
  target_include_directories(shoal_idl_fastdds PUBLIC ${PROJECT_BINARY_DIR})
  target_link_libraries(shoal_idl_fastdds PUBLIC fastrtps fastcdr)
endif()

if(SHOAL_HAVE_CYCLONEDDS)
  set(out ${PROJECT_BINARY_DIR}/idl/cyclonedds)
  # -t: no type information in the descriptors; types match by name, as
  # Fast DDS's do (it sends none either, see common/transport).
  add_custom_command(OUTPUT ${out}/shoal.c ${out}/shoal.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${out}
    COMMAND ${IDLC} -t -Wno-implicit-extensibility -o ${out} ${SHOAL_IDL}
    DEPENDS ${SHOAL_IDL}
    COMMENT "idlc idl/shoal.idl")
  add_library(shoal_idl_cyclonedds STATIC ${out}/shoal.c)
  target_include_directories(shoal_idl_cyclonedds PUBLIC ${PROJECT_BINARY_DIR})
  target_link_libraries(shoal_idl_cyclonedds PUBLIC CycloneDDS::ddsc)
endif()
