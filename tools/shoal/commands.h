// The subcommands of `shoal`. Each Add* registers its options on the app and
// sets `*run` to the function the subcommand runs; that function returns the
// process exit code and reports failures by throwing (main prints one line).
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>

#include "common/base/text.h"
#include "common/config/config.h"
#include "common/control/make_controller.h"
#include "common/nn/network.h"
#include "common/train/sim_task.h"

namespace shoal::cli {

using RunFn = std::function<int()>;

// The long names of the options given on the command line (after parsing):
// an option that overrides the scenario only when given must not also be
// skipped when given an out-of-range value, which a sentinel default would.
inline std::set<std::string> GivenOptions(const CLI::App& cmd) {
  std::set<std::string> given;
  for (const CLI::Option* opt : cmd.get_options())
    if (opt->count() > 0) given.insert(opt->get_name());
  return given;
}

// A --seed given on the command line: the scenario's seeds are unsigned.
inline void CheckSeed(const std::set<std::string>& given, int64_t seed) {
  if (given.count("--seed") && seed < 0)
    throw std::invalid_argument("--seed " + std::to_string(seed) + ": expected >= 0");
}

void AddTrainSim(CLI::App& app, RunFn* run);
void AddFormation(CLI::App& app, RunFn* run);
void AddDemo(CLI::App& app, RunFn* run);
void AddBench(CLI::App& app, RunFn* run);
// shoal bench listener (bench_listener.cc).
int BenchListener(int repeats);
void AddLaunch(CLI::App& app, RunFn* run);
void AddEvaluate(CLI::App& app, RunFn* run);
void AddExplore(CLI::App& app, RunFn* run);
void AddMemory(CLI::App& app, RunFn* run);
void AddLearn(CLI::App& app, RunFn* run);
void AddQLearn(CLI::App& app, RunFn* run);
void AddStudy(CLI::App& app, RunFn* run);
void AddBands(CLI::App& app, RunFn* run);
void AddFarm(CLI::App& app, RunFn* run);
void AddHistory(CLI::App& app, RunFn* run);
void AddObserve(CLI::App& app, RunFn* run);  // shoal observe (observe_cmd.cc)
void AddRecord(CLI::App& app, RunFn* run);  // shoal record, record inspect, replay
// Controllers by name (learn::ParseController: qtable:FILE too); throws
// std::runtime_error when none is given.
std::vector<control::ControllerSpec> ParseControllers(const std::vector<std::string>& names);

using config::LoadedScenario;
using config::LoadScenario;
using config::ApplyOverrides;

// Grows `sessions` networks and returns the one that scores best on a fresh
// validation set, writing the network, the table and the plot into `out_dir`.
struct TrainOutcome {
  nn::Network network;
  double validation = 0;        // mean cost over the validation tests (what cost_kind says)
  std::string cost_kind;        // train::CostKind
  bool cost_is_distance = true;  // train::CostIsDistance: validation is a distance alone
  std::string network_path;
  std::string report_path;
  std::vector<double> final_best;  // per session
  double wall_seconds = 0;
};
// "mean distance 0.353 m", or the cost and what it counts when it is not the distance alone.
std::string ValidationText(const TrainOutcome& t);
// With cfg.choose_in_formation, `formation_cfg` is the scenario's formation.
TrainOutcome RunTrainSessions(const proto::TrainConfig& cfg, const config::Source& src, const std::string& out_dir,
                              const std::string& network_path, int threads, bool plot, bool quiet,
                              const proto::FormationConfig* formation_cfg = nullptr,
                              const config::Source* formation_src = nullptr);

}  // namespace shoal::cli
