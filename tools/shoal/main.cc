// shoal: the command-line tool. `shoal --help` lists the subcommands.
#include <google/protobuf/stubs/common.h>

#include <CLI/CLI.hpp>
#include <iostream>

#include "tools/shoal/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"shoal: robots that learn to hold a formation by ear (McDowell 2005, chapter 3 and on)"};
  app.require_subcommand(1);
  shoal::cli::RunFn run;
  shoal::cli::AddTrainSim(app, &run);
  shoal::cli::AddFormation(app, &run);
  shoal::cli::AddDemo(app, &run);
  shoal::cli::AddBench(app, &run);
  shoal::cli::AddLaunch(app, &run);
  shoal::cli::AddEvaluate(app, &run);
  shoal::cli::AddExplore(app, &run);
  shoal::cli::AddMemory(app, &run);
  shoal::cli::AddLearn(app, &run);
  shoal::cli::AddQLearn(app, &run);
  shoal::cli::AddStudy(app, &run);
  shoal::cli::AddBands(app, &run);
  shoal::cli::AddFarm(app, &run);
  shoal::cli::AddHistory(app, &run);
  shoal::cli::AddRecord(app, &run);
  shoal::cli::AddObserve(app, &run);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help is a ParseError too; every other one is bad input: one line, exit 2.
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
    std::cerr << "shoal: " << e.what() << " (see shoal --help, or shoal COMMAND --help)\n";
    return 2;
  }
  try {
    return run();
  } catch (const std::exception& e) {
    std::cerr << "shoal: " << e.what() << "\n";
    return 2;
  }
}
