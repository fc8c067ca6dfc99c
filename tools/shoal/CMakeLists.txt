# shoal launch's process plan and supervisor, a library so that its plan is unit-tested.
shoal_cc_library(NAME launch SRCS launch.cc DEPS shoal::config shoal::security shoal::base nlohmann_json::nlohmann_json)
shoal_cc_test(NAME launch_test SRCS test/launch_test.cc DEPS shoal::launch)

add_executable(shoal main.cc train_sim.cc formation_cmd.cc bench_cmd.cc report.cc launch_cmd.cc bench_dds.cc bench_discovery.cc evaluate_cmd.cc explore_cmd.cc memory_cmd.cc learn_cmd.cc learner_flags.cc study_cmd.cc bench_listener.cc bands_cmd.cc farm_cmd.cc bench_farm.cc history_cmd.cc record_cmd.cc observe_cmd.cc)
target_compile_options(shoal PRIVATE ${SHOAL_WARNINGS})
target_link_libraries(shoal PRIVATE shoal::launch shoal::config shoal::train shoal::formation shoal::nn shoal::evaluate shoal::memory shoal::learn shoal::study shoal::acoustics shoal::anytime shoal::service_common shoal::fleet shoal::record shoal::record_service shoal::observer
  CLI11::CLI11 nlohmann_json::nlohmann_json)
# What the binaries read at run time (plot scripts, the benchmark's peer and
# network) is copied to share/shoal/ beside them, as an install lays it out,
# so that neither needs the source tree.
set(share ${PROJECT_BINARY_DIR}/share/shoal)
file(GLOB plots CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tools/plot/*.py)
foreach(f ${plots})
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${share}/plot/${name} COPYONLY)
endforeach()
configure_file(${PROJECT_SOURCE_DIR}/tools/bench/deap_peer.py ${share}/bench/deap_peer.py COPYONLY)
configure_file(${PROJECT_SOURCE_DIR}/tests/data/follower.txtpb ${share}/data/follower.txtpb COPYONLY)
# shoal observe --study detection's default, as the install's share/shoal/config has it.
configure_file(${PROJECT_SOURCE_DIR}/config/scenarios/changing_environment.txtpb ${share}/config/scenarios/changing_environment.txtpb COPYONLY)
configure_file(${PROJECT_SOURCE_DIR}/tools/make-certs ${share}/bin/make-certs COPYONLY)
install(TARGETS shoal RUNTIME DESTINATION bin)
install(DIRECTORY ${share}/ DESTINATION share/shoal)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/ DESTINATION share/shoal/config)
# The binary sits at the top of the build tree, where tools/demo and tests look for it.
set_target_properties(shoal PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# shoal launch starts these; they sit beside the shoal binary.
add_dependencies(shoal shoal-world shoal-robot shoal-console shoal-farm)
