// The registry's learner settings as command-line flags, for every command
// that learns (shoal learn, shoal study --part ambiguity): one list of
// flags, help and defaults, common/learn/registry.h.
#pragma once

#include <CLI/CLI.hpp>
#include <deque>
#include <string>
#include <vector>

#include "common/learn/registry.h"

namespace shoal::cli {

class LearnerFlags {
 public:
  // Adds every learner option to `cmd`, with help made from the registry.
  void AddTo(CLI::App* cmd);
  // `base` (the defaults, or a scenario's learn { }) with the options given
  // on the command line applied.
  learn::LearnerParams Params(const learn::LearnerParams& base = {}) const;
  // The flags given on the command line, for refusing them where unused.
  std::vector<std::string> Given() const;

 private:
  struct Bound {
    const learn::LearnerOption* option;
    CLI::Option* cli;
    size_t slot;
  };
  std::vector<Bound> bound_;
  std::deque<int> ints_;
  std::deque<double> doubles_;
  std::deque<bool> flags_;
};

}  // namespace shoal::cli
