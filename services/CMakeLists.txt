# The DDS participants. Each is a thin adapter: the logic is in a
# *_service library (testable on the in-memory transport), main.cc parses flags.
shoal_cc_library(NAME service_common
  SRCS common/service.cc
  DEPS shoal::transport shoal::nn shoal::memory CLI11::CLI11)

shoal_cc_library(NAME world_service
  SRCS world/world_service.cc
  DEPS shoal::service_common shoal::formation shoal::fleet nlohmann_json::nlohmann_json)
shoal_cc_library(NAME robot_service
  SRCS robot/robot_service.cc
  DEPS shoal::service_common shoal::control shoal::formation shoal::memory shoal::anytime shoal::learn shoal::observer shoal::fleet)
shoal_cc_library(NAME console_service
  SRCS console/console_service.cc
  DEPS shoal::service_common shoal::formation shoal::acoustics shoal::fleet)

shoal_cc_library(NAME farm_service
  SRCS farm/farm_service.cc
  DEPS shoal::service_common shoal::farm shoal::fleet)

# shoal record and shoal replay: participants of the CLI, not processes of their own.
shoal_cc_library(NAME record_service
  SRCS record/recorder.cc record/player.cc record/topic_list.cc
  DEPS shoal::service_common shoal::record)

shoal_cc_library(NAME audio_service
  SRCS audio/audio_service.cc audio/alsa_pcm.cc
  DEPS shoal::service_common shoal::acoustics ALSA::ALSA)

# What the mains share: their common flags and the scenario they lead to.
shoal_cc_library(NAME service_main
  SRCS main/scenario_flags.cc
  DEPS shoal::service_common shoal::config)

foreach(svc world robot console audio farm)
  add_executable(shoal-${svc} ${svc}/main.cc)
  target_compile_options(shoal-${svc} PRIVATE ${SHOAL_WARNINGS})
  target_link_libraries(shoal-${svc} PRIVATE shoal::${svc}_service shoal::service_main shoal::config)
  set_target_properties(shoal-${svc} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
  install(TARGETS shoal-${svc} RUNTIME DESTINATION bin)
endforeach()

shoal_cc_test(NAME services_test
  SRCS test/services_test.cc
  DEPS shoal::world_service shoal::robot_service shoal::console_service shoal::fleet nlohmann_json::nlohmann_json)
shoal_cc_test(NAME record_service_test
  SRCS test/record_service_test.cc
  DEPS shoal::record_service shoal::record)

# The hardware path through ALSA file-backed PCMs and real DDS (spawns shoal-audio),
# and through a test sound card (an ALSA ioplug plugin) that refuses rates and
# channel counts, reads short, overruns and stalls as real cards do.
if(BUILD_TESTING)
  add_library(asound_module_pcm_shoal_test MODULE test/alsa_test_pcm.cc)
  target_compile_options(asound_module_pcm_shoal_test PRIVATE ${SHOAL_WARNINGS})
  # alsa-lib names a plugin's version symbol only in a PIC build.
  target_compile_definitions(asound_module_pcm_shoal_test PRIVATE PIC)
  target_link_libraries(asound_module_pcm_shoal_test PRIVATE ALSA::ALSA)
endif()
shoal_cc_test(NAME audio_path_test
  SRCS test/audio_path_test.cc
  DEPS shoal::acoustics shoal::transport shoal::memory shoal::security
  LABELS integration
  DEFINES SHOAL_BINARY_DIR="${PROJECT_BINARY_DIR}" SHOAL_ALSA_TEST_PLUGIN="$<TARGET_FILE:asound_module_pcm_shoal_test>"
          SHOAL_MAKE_CERTS="${PROJECT_SOURCE_DIR}/tools/make-certs")
add_dependencies(audio_path_test shoal-audio shoal-robot shoal-console asound_module_pcm_shoal_test)
