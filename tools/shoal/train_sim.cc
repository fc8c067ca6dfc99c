// shoal train-sim: grow a follower (or seeker) network by the seed's elite GA
// in the simulator (§3.4-3.5, fig 3.8).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <iostream>
#include <sstream>

#include <google/protobuf/text_format.h>

#include <algorithm>
#include <cmath>
#include <tuple>

#include "common/base/atomic_file.h"
#include "common/control/network_controller.h"
#include "common/formation/formation.h"
#include "common/nn/network_file.h"
#include "tools/shoal/commands.h"
#include "tools/shoal/report.h"

namespace shoal::cli {

namespace {

std::string Join(const std::vector<std::string>& parts) {
  std::string out;
  for (const auto& p : parts) out += (out.empty() ? "" : " ") + p;
  return out;
}

// The scenario's formation driven by `net`, for choosing among sessions.
formation::FormationResult FormationTrial(const formation::FormationParams& params, const config::LeaderPlan& plan,
                                          const nn::Network& net) {
  std::unique_ptr<sim::LeaderPilot> pilot = plan.MakePilot();
  const auto shared = std::make_shared<const nn::Network>(net);
  const auto body = control::BodyLimits::From(params.sim);
  return formation::RunFormation(params, *pilot, plan.start_heading, plan.start, [&](int) {
    return std::make_unique<control::NetworkController>(shared, body);
  });
}

}  // namespace

TrainOutcome RunTrainSessions(const proto::TrainConfig& cfg, const config::Source& src, const std::string& out_dir,
                              const std::string& network_path, int threads, bool plot, bool quiet,
                              const proto::FormationConfig* formation_cfg, const config::Source* formation_src) {
  const train::TrainParams base = config::ToTrainParams(cfg, src);
  // Parsed before any session grows, so that a bad formation section is reported at once.
  std::optional<formation::FormationParams> trial;
  std::optional<config::LeaderPlan> trial_leader;
  if (cfg.choose_in_formation()) {
    if (formation_cfg == nullptr)
      src.Fail(cfg, "choose_in_formation", "choose_in_formation: the scenario has no formation section to choose in");
    trial = config::ToFormationParams(*formation_cfg, *formation_src);
    trial->record = false;
    trial_leader = config::ToLeaderPlan(*formation_cfg, *formation_src);
  }
  ThreadPool pool(threads >= 0 ? threads : cfg.ga().threads());
  const bool tty = !quiet && isatty(STDERR_FILENO);
  const auto t0 = std::chrono::steady_clock::now();

  std::vector<train::TrainResult> sessions;
  for (int s = 0; s < cfg.sessions(); ++s) {
    train::TrainParams p = base;
    p.ga.seed = cfg.seed() + static_cast<uint64_t>(s);
    auto progress = [&](const ga::GenerationStats& st) {
      if (tty)
        std::fprintf(stderr, "\rsession %d/%d  generation %3d/%d  best %.3f m  mean %.3f m   ", s + 1, cfg.sessions(),
                     st.generation, p.ga.generations - 1, st.best, st.mean);
    };
    sessions.push_back(train::GrowController(p, pool, std::nullopt, progress));
  }
  if (tty) std::fprintf(stderr, "\n");
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // Each session's winner scored best on one random test; compare them on a
  // common, fresh set of tests before choosing the one to keep.
  constexpr int kValidationTests = 50;
  train::TaskParams validation = base.task;
  validation.tests = kValidationTests;
  int best = 0;
  std::vector<double> scores;
  for (size_t s = 0; s < sessions.size(); ++s) {
    Rng rng = Rng::Derive(cfg.seed(), 0x76616cULL);  // "val": the same tests for every session
    scores.push_back(train::EvaluateNetwork(sessions[s].best, validation, rng));
    if (scores[s] < scores[best]) best = static_cast<int>(s);
  }
  // choose_in_formation: rank by what the formation needs, lexicographically.
  nlohmann::json trials = nlohmann::json::array();
  if (trial) {
    // Fewest lost, then siblings apart, then the widest closest approach of
    // two siblings (the margin a session keeps, to a tenth of a metre, so
    // that margins alike leave it to the mean distance), then the mean distance.
    std::vector<std::tuple<int, int, double, double>> rank;
    for (size_t s = 0; s < sessions.size(); ++s) {
      const formation::FormationResult r = FormationTrial(*trial, *trial_leader, sessions[s].best);
      const bool siblings_touch = r.sibling_min_separation <= trial->sim.collision_radius;
      const double margin = std::isfinite(r.sibling_min_separation) ? std::round(10 * r.sibling_min_separation) / 10 : 0.0;
      rank.emplace_back(r.lost_leader_events, siblings_touch ? 1 : 0, -margin, r.mean_distance);
      trials.push_back({{"session", s},
                        {"lost_leader_events", r.lost_leader_events},
                        {"sibling_min_separation", std::isfinite(r.sibling_min_separation) ? r.sibling_min_separation : -1.0},
                        {"mean_distance", r.mean_distance}});
    }
    best = static_cast<int>(std::min_element(rank.begin(), rank.end()) - rank.begin());
  }

  TrainOutcome out{sessions[best].best, scores[best], {}, {}, {}, wall};
  nn::Provenance prov;
  prov.learner = cfg.task() == proto::SEEK ? "sim-ga-seek" : "sim-ga-follow";
  std::string params_text;
  google::protobuf::TextFormat::PrintToString(cfg, &params_text);
  prov.parameters = params_text;
  prov.seed = cfg.seed() + static_cast<uint64_t>(best);
  prov.fitness = scores[best];
  prov.fitness_kind = std::string(cfg.task() == proto::SEEK ? "seek cost" : "mean distance to leader, m") + " over " +
                      std::to_string(kValidationTests) + " validation tests";
  prov.version = 1;
  prov.created_utc = NowUtc();

  namespace fs = std::filesystem;
  out.network_path = network_path.empty() ? (fs::path(out_dir) / "network.pb").string() : network_path;
  nn::SaveNetwork(out.network_path, out.network, prov);
  // The seed's own text format beside it, for people and for the seed's tools.
  nn::SaveNetwork((fs::path(out_dir) / "network.txt").string(), out.network, prov, {1, 0});

  using nlohmann::json;
  json js = json::array();
  size_t longest = 0;
  for (size_t s = 0; s < sessions.size(); ++s) {
    js.push_back({{"seed", cfg.seed() + s},
                  {"history", HistoryToJson(sessions[s].ga.history)},
                  {"final_best", sessions[s].ga.best_score},
                  {"validation", scores[s]},
                  {"stalled", sessions[s].ga.stalled}});
    longest = std::max(longest, sessions[s].ga.history.size());
    out.final_best.push_back(sessions[s].ga.best_score);
  }
  json mean_curve = json::array();
  std::ostringstream csv;
  csv << "generation,mean_best,mean_mean,sessions\n";
  for (size_t g = 0; g < longest; ++g) {
    double b = 0, m = 0;
    int k = 0;
    for (const auto& s : sessions)
      if (g < s.ga.history.size()) {
        b += s.ga.history[g].best;
        m += s.ga.history[g].mean;
        ++k;
      }
    mean_curve.push_back({{"generation", g}, {"best", b / k}, {"mean", m / k}, {"sessions", k}});
    csv << g << "," << b / k << "," << m / k << "," << k << "\n";
  }
  json report = {{"kind", "train-sim"},
                 {"task", cfg.task() == proto::SEEK ? "seek" : "follow"},
                 {"population", base.ga.population},
                 {"generations", base.ga.generations},
                 {"mutation_rate", base.ga.mutation_rate},
                 {"elite_fraction", base.ga.elite_fraction},
                 {"collisions", base.task.sim.collisions},
                 {"sessions", js},
                 {"mean_curve", mean_curve},
                 {"chosen_session", best},
                 {"formation_trials", trials},
                 {"validation_tests", kValidationTests},
                 {"validation", scores[best]},
                 {"network", out.network_path},
                 {"wall_seconds", wall},
                 {"threads", pool.size()}};
  out.report_path = (fs::path(out_dir) / "train.json").string();
  WriteJson(out.report_path, report);
  WriteFileAtomic((fs::path(out_dir) / "train.csv").string(), csv.str());
  if (plot) Plot("plot_train.py", out.report_path, (fs::path(out_dir) / "train").string());
  return out;
}

void AddTrainSim(CLI::App& app, RunFn* run) {
  auto* cmd = app.add_subcommand("train-sim", "Grow a follower (or seeker) network with the elite GA in the simulator (fig 3.8)");
  struct Opts {
    std::string config, out = "reports/train", network, task;
    int sessions = 0, population = 0, generations = 0, threads = -1;
    double mutation = -1;
    int64_t seed = -1;
    bool json = false, no_plot = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--config", o->config, "Scenario file (its train { } section); default: the built-in demo scenario");
  cmd->add_option("--sessions", o->sessions, "Training sessions with seeds seed, seed+1, ... (fig 3.8 uses 10)");
  cmd->add_option("--seed", o->seed, "Seed of the first session");
  cmd->add_option("--population", o->population, "Population size n");
  cmd->add_option("--generations", o->generations, "Generations M");
  cmd->add_option("--mutation-rate", o->mutation, "Per-gene mutation probability (seed: 0.3)");
  cmd->add_option("--task", o->task, "follow or seek")->check(CLI::IsMember({"follow", "seek"}));
  cmd->add_option("--threads", o->threads, "Fitness threads (0 = all cores); results do not depend on it");
  cmd->add_option("-o,--out", o->out, "Report folder");
  cmd->add_option("--network-out", o->network, "Where to write the network (.pb, .txtpb or seed .txt); default OUT/network.pb");
  cmd->add_flag("--json", o->json, "Print the summary as JSON");
  cmd->add_flag("--no-plot", o->no_plot, "Skip the PNG plot");
  *run = nullptr;
  cmd->callback([o, run, cmd] {
    const std::set<std::string> given = GivenOptions(*cmd);
    *run = [o, given] {
      if (given.count("--threads") && o->threads < 0)
        throw std::invalid_argument("--threads " + std::to_string(o->threads) + ": expected >= 0 (0 = all cores)");
      CheckSeed(given, o->seed);
      LoadedScenario s = LoadScenario(o->config);
      std::vector<std::string> t;
      if (given.count("--sessions")) t.push_back("sessions: " + std::to_string(o->sessions));
      if (given.count("--seed")) t.push_back("seed: " + std::to_string(o->seed));
      if (!o->task.empty()) t.push_back(std::string("task: ") + (o->task == "seek" ? "SEEK" : "FOLLOW"));
      std::vector<std::string> g;
      if (given.count("--population")) g.push_back("population: " + std::to_string(o->population));
      if (given.count("--generations")) g.push_back("generations: " + std::to_string(o->generations));
      if (given.count("--mutation-rate")) g.push_back("mutation_rate: " + TextNumber(o->mutation));
      if (!g.empty()) t.push_back("ga { " + Join(g) + " }");
      if (!t.empty()) ApplyOverrides("train { " + Join(t) + " }", &s);
      const config::Source src = s.source->Nested(s.msg, "train");
      const config::Source fsrc = s.source->Nested(s.msg, "formation");
      TrainOutcome r = RunTrainSessions(s.msg.train(), src, o->out, o->network, o->threads, !o->no_plot, o->json,
                                        s.msg.has_formation() ? &s.msg.formation() : nullptr, &fsrc);
      if (o->json) {
        std::cout << nlohmann::json({{"network", r.network_path},
                                     {"report", r.report_path},
                                     {"validation_mean_distance", r.validation},
                                     {"final_best", r.final_best},
                                     {"wall_seconds", r.wall_seconds}})
                         .dump(1)
                  << "\n";
      } else {
        std::cout << "grew " << s.msg.train().sessions() << " session(s) in " << Fixed(r.wall_seconds, 2)
                  << " s; chosen network: mean distance " << Fixed(r.validation, 3)
                  << " m over 50 fresh validation tests\n"
                  << "network: " << r.network_path << "\nreport:  " << r.report_path << " (+ train.csv, train.png)\n";
      }
      return 0;
    };
  });
}

}  // namespace shoal::cli
