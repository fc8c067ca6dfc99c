add_executable(shoal main.cc train_sim.cc formation_cmd.cc bench_cmd.cc report.cc launch.cc launch_cmd.cc bench_dds.cc evaluate_cmd.cc learn_cmd.cc study_cmd.cc bench_listener.cc bands_cmd.cc)
target_compile_options(shoal PRIVATE ${SHOAL_WARNINGS})
target_link_libraries(shoal PRIVATE shoal::config shoal::train shoal::formation shoal::nn shoal::evaluate shoal::memory shoal::learn shoal::acoustics
  CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(shoal PRIVATE SHOAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The binary sits at the top of the build tree, where tools/demo and tests look for it.
set_target_properties(shoal PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# shoal launch starts these; they sit beside the shoal binary.
add_dependencies(shoal shoal-world shoal-robot shoal-console)
