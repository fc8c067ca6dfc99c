// The shape every service's main() shares: parse flags, run, and turn any
// failure into one line on stderr and a non-zero exit, with the exit codes
// of the shoal tool: 0 done, 2 bad input or a failure (the message says
// which). A service may add codes of its own for outcomes a launcher acts
// on (shoal-world: 3, stopped before the scenario's end).
#pragma once

#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <functional>
#include <string>
#include <vector>

namespace shoal::service {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 2;

// --help prints and exits 0; any other parse error, or an exception thrown
// by `run`, is one "NAME: error: ..." line and kExitFailure; otherwise
// whatever `run` returns.
inline int ServiceMain(CLI::App& app, int argc, char** argv, const std::function<int()>& run) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
    std::fprintf(stderr, "%s: error: %s (see %s --help)\n", app.get_name().c_str(), e.what(), app.get_name().c_str());
    return kExitFailure;
  }
  try {
    return run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", app.get_name().c_str(), e.what());
    return kExitFailure;
  }
}

// --set TEXT, repeatable: a textproto fragment merged over the scenario
// (config::ApplyOverrides), so that one scenario file serves a fleet of any
// size: a container passes 'formation { robots: 20 }'.
inline CLI::Option* AddSetOption(CLI::App& app, std::vector<std::string>* sets) {
  return app
      .add_option("--set", *sets,
                  "Override the scenario with a textproto fragment, e.g. 'formation { robots: 20 }' (repeatable)")
      ->allow_extra_args(false);
}

// --event-log FILE: append what the process does, one JSON event a line,
// to the fleet's history (`shoal history check`, common/fleet/history.h);
// "{host}" is the host name.
inline CLI::Option* AddEventLogOption(CLI::App& app, std::string* path) {
  return app.add_option("--event-log", *path,
                        "Append what this process does to FILE, for shoal history check (JSON lines; {host}: the host name)");
}

}  // namespace shoal::service
