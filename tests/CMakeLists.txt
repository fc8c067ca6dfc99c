# End-to-end tests of the command-line tool (bad input, outputs, demo).
add_test(NAME cli_bad_input COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_bad_input_test.sh $<TARGET_FILE:shoal>)
set_tests_properties(cli_bad_input PROPERTIES LABELS "cli" TIMEOUT 120)
add_test(NAME cli_train_and_formation COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_run_test.sh $<TARGET_FILE:shoal>)
set_tests_properties(cli_train_and_formation PROPERTIES LABELS "cli" TIMEOUT 300)
add_test(NAME cli_memory_and_evaluate COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_memory_evaluate_test.sh $<TARGET_FILE:shoal>)
add_test(NAME cli_tables COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tables_test.sh)
add_test(NAME cli_observe COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_observe_test.sh $<TARGET_FILE:shoal>)
set_tests_properties(cli_tables PROPERTIES LABELS "cli" TIMEOUT 60)
set_tests_properties(cli_observe PROPERTIES LABELS "cli" TIMEOUT 180)
# ~95 s on 2 idle cores: room for a busy machine.
set_tests_properties(cli_memory_and_evaluate PROPERTIES LABELS "cli" TIMEOUT 300)

# Integration tests (label "integration"): the real service binaries as
# separate processes over real DDS. Each test uses a DDS domain of its own.
set(IT ${CMAKE_CURRENT_SOURCE_DIR}/integration)
add_test(NAME integration_lockstep_fastdds COMMAND ${IT}/lockstep_match_test.sh ${PROJECT_BINARY_DIR} --dds fastdds)
add_test(NAME integration_lockstep_cyclonedds COMMAND ${IT}/lockstep_match_test.sh ${PROJECT_BINARY_DIR} --dds cyclonedds)
add_test(NAME integration_lockstep_robots_on_cyclonedds_world_on_fastdds
  COMMAND ${IT}/lockstep_match_test.sh ${PROJECT_BINARY_DIR} --world-dds fastdds --console-dds fastdds --robot-dds cyclonedds)
# Hosts of 2 robots each, batched (one sample per host per tick each way): the same poses.
add_test(NAME integration_lockstep_batched_hosts COMMAND ${IT}/lockstep_match_test.sh ${PROJECT_BINARY_DIR} --robots-per-process 2)
add_test(NAME integration_lockstep_batched_hosts_cyclonedds
  COMMAND ${IT}/lockstep_match_test.sh ${PROJECT_BINARY_DIR} --robots-per-process 2 --dds cyclonedds)
add_test(NAME integration_realtime_hold COMMAND ${IT}/realtime_hold_test.sh ${PROJECT_BINARY_DIR})
add_test(NAME integration_robot_restart COMMAND ${IT}/robot_restart_test.sh ${PROJECT_BINARY_DIR})
add_test(NAME integration_faults COMMAND ${IT}/faults_test.sh ${PROJECT_BINARY_DIR})
add_test(NAME integration_farm COMMAND ${IT}/farm_test.sh ${PROJECT_BINARY_DIR})
add_test(NAME integration_anytime_loop COMMAND ${IT}/anytime_loop_test.sh ${PROJECT_BINARY_DIR})
add_test(NAME integration_graph_observer COMMAND ${IT}/graph_observer_test.sh ${PROJECT_BINARY_DIR})
add_test(NAME integration_acoustic_lockstep COMMAND ${IT}/acoustic_lockstep_test.sh ${PROJECT_BINARY_DIR})
# A short libFuzzer run of every parser (tests/fuzz/README.md): builds a
# clang tree of its own in build/fuzz/ the first time (some minutes).
add_test(NAME fuzz_short COMMAND ${PROJECT_SOURCE_DIR}/tools/fuzz --seconds 20)
set_tests_properties(fuzz_short PROPERTIES LABELS "fuzz" TIMEOUT 1800
  ENVIRONMENT "SHOAL_FUZZ_BUILD_DIR=${PROJECT_BINARY_DIR}/fuzz")
# DDS-Security: who may push a controller, and faulty keystores (tools/make-certs).
add_test(NAME integration_security COMMAND ${IT}/security_test.sh ${PROJECT_BINARY_DIR})
set_tests_properties(integration_security PROPERTIES SKIP_RETURN_CODE 77 LABELS "integration" TIMEOUT 300)
# DDS-Security on Cyclone DDS, and what secure Fast DDS <-> Cyclone DDS does.
add_test(NAME integration_security_cyclone COMMAND ${IT}/security_cyclone_test.sh ${PROJECT_BINARY_DIR})
set_tests_properties(integration_security_cyclone PROPERTIES SKIP_RETURN_CODE 77 LABELS "integration" TIMEOUT 180)
# shoal record / replay: a lockstep session replayed into a fresh robot, bit for bit; a cut recording.
add_test(NAME integration_record_replay COMMAND ${IT}/record_replay_test.sh ${PROJECT_BINARY_DIR})
set_tests_properties(integration_record_replay PROPERTIES LABELS "integration" TIMEOUT 180)
# bench discovery's peers find each other and report it (figures not checked).
add_test(NAME integration_bench_discovery COMMAND ${IT}/bench_discovery_test.sh ${PROJECT_BINARY_DIR})
set_tests_properties(integration_bench_discovery PROPERTIES LABELS "integration" TIMEOUT 120)
add_test(NAME integration_console_keyboard COMMAND ${IT}/console_keyboard_test.sh ${PROJECT_BINARY_DIR})
set_tests_properties(integration_console_keyboard PROPERTIES SKIP_RETURN_CODE 77 LABELS "integration" TIMEOUT 120)
add_test(NAME integration_several_hosts_netns COMMAND ${IT}/netns_test.sh ${PROJECT_BINARY_DIR})
add_test(NAME integration_farm_several_hosts_netns COMMAND ${IT}/farm_netns_test.sh ${PROJECT_BINARY_DIR})
# A discovery server back on a new address: the fleet follows it by name.
add_test(NAME integration_discovery_server_netns COMMAND ${IT}/discovery_server_test.sh ${PROJECT_BINARY_DIR})
# Loss on every robot's UDP: lockstep exact at 40 %, real time holds at 20 %
# (the full table: tests/integration/fault_matrix.sh build).
add_test(NAME integration_faults_netns COMMAND ${IT}/fault_matrix.sh ${PROJECT_BINARY_DIR} --quick)
# Exit 77: not root, so no network namespaces; ctest reports it as skipped.
# The fleet in docker-compose (label "compose"): starts dockerd if none runs,
# builds the images once (tools/fleet image), skips (77) without root.
add_test(NAME compose_fleet COMMAND ${IT}/compose_test.sh ${PROJECT_BINARY_DIR})
set_tests_properties(compose_fleet PROPERTIES SKIP_RETURN_CODE 77 LABELS "compose" TIMEOUT 900 RUN_SERIAL TRUE)
set_tests_properties(integration_several_hosts_netns integration_farm_several_hosts_netns integration_faults_netns
  integration_discovery_server_netns PROPERTIES
  SKIP_RETURN_CODE 77 LABELS "integration" TIMEOUT 300 RUN_SERIAL TRUE)
set_tests_properties(integration_faults_netns PROPERTIES TIMEOUT 420)
set_tests_properties(integration_lockstep_fastdds integration_lockstep_cyclonedds
  integration_lockstep_robots_on_cyclonedds_world_on_fastdds integration_lockstep_batched_hosts
  integration_lockstep_batched_hosts_cyclonedds integration_realtime_hold
  integration_robot_restart integration_faults integration_acoustic_lockstep integration_farm integration_anytime_loop integration_graph_observer
  PROPERTIES LABELS "integration" TIMEOUT 300)
# Real-time runs measure the machine as much as the code: give them the machine.
set_tests_properties(integration_realtime_hold integration_robot_restart PROPERTIES RUN_SERIAL TRUE)
