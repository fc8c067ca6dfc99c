// The shape every service's main() shares: parse flags, run, and turn any
// failure into one line on stderr and a non-zero exit.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <functional>

namespace shoal::service {

// Exit 1 on a bad flag or a failure thrown as an exception (its message is
// the line printed), else whatever `run` returns.
inline int ServiceMain(CLI::App& app, int argc, char** argv, const std::function<int()>& run) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    return run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", app.get_name().c_str(), e.what());
    return 1;
  }
}

}  // namespace shoal::service
