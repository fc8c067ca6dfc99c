# Compiles the default scenario and the built-in courses into the binaries, so
# that `shoal demo` runs with no files beside it.
set(SHOAL_EMBEDDED_SCENARIO ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/demo.txtpb)
file(GLOB SHOAL_EMBEDDED_COURSES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/courses/*.txtpb)
set(SHOAL_EMBEDDED_HEADER ${PROJECT_BINARY_DIR}/config/embedded_config.h)
add_custom_command(
  OUTPUT ${SHOAL_EMBEDDED_HEADER}
  COMMAND ${CMAKE_COMMAND} -DOUT=${SHOAL_EMBEDDED_HEADER} -DSCENARIO=${SHOAL_EMBEDDED_SCENARIO}
          "-DCOURSES=${SHOAL_EMBEDDED_COURSES}" -P ${PROJECT_SOURCE_DIR}/cmake/embed_config.cmake
  DEPENDS ${SHOAL_EMBEDDED_SCENARIO} ${SHOAL_EMBEDDED_COURSES} ${PROJECT_SOURCE_DIR}/cmake/embed_config.cmake
  COMMENT "Embedding default scenario and courses"
  VERBATIM)
add_custom_target(shoal_embedded_config_gen DEPENDS ${SHOAL_EMBEDDED_HEADER})
add_library(shoal_embedded_config INTERFACE)
add_library(shoal::embedded_config ALIAS shoal_embedded_config)
add_dependencies(shoal_embedded_config shoal_embedded_config_gen)
target_include_directories(shoal_embedded_config INTERFACE ${PROJECT_BINARY_DIR})
