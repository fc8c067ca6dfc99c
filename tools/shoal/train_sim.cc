// shoal train-sim: grow a follower (or seeker) network by the dissertation's elite GA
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
#include "common/train/sessions.h"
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

// The sessions as the scenario's train { } section (and, with
// choose_in_formation, its formation { }) describe them. Parsed before any
// session grows, so that a bad section is reported at once.
train::SessionsParams SessionsFrom(const proto::TrainConfig& cfg, const config::Source& src,
                                   const proto::FormationConfig* formation_cfg, const config::Source* formation_src) {
  train::SessionsParams p;
  p.base = config::ToTrainParams(cfg, src);
  p.sessions = cfg.sessions();
  p.seed = cfg.seed();
  if (cfg.choose_in_formation()) {
    if (formation_cfg == nullptr)
      src.Fail(cfg, "choose_in_formation", "choose_in_formation: the scenario has no formation section to choose in");
    p.formation = config::ToFormationParams(*formation_cfg, *formation_src);
    p.leader = config::ToLeaderPlan(*formation_cfg, *formation_src);
  }
  return p;
}

nn::Provenance TrainProvenance(const proto::TrainConfig& cfg, const train::SessionsParams& p, const train::Sessions& s) {
  nn::Provenance prov;
  prov.learner = cfg.task() == proto::SEEK ? "sim-ga-seek" : "sim-ga-follow";
  google::protobuf::TextFormat::PrintToString(cfg, &prov.parameters);
  prov.seed = s.chosen_seed(p);
  prov.fitness = s.validation[static_cast<size_t>(s.chosen)];
  prov.fitness_kind = train::CostKind(p.base.task) + " over " + std::to_string(p.validation_tests) + " validation tests";
  prov.version = 1;
  prov.created_utc = NowUtc();
  return prov;
}

nlohmann::json TrainReport(const proto::TrainConfig& cfg, const train::SessionsParams& p, const train::Sessions& s,
                           const std::string& network_path, double wall, size_t threads, std::string* csv) {
  using nlohmann::json;
  json sessions = json::array();
  for (size_t k = 0; k < s.grown.size(); ++k)
    sessions.push_back({{"seed", p.seed + k},
                        {"history", HistoryToJson(s.grown[k].ga.history)},
                        {"final_best", s.grown[k].ga.best_score},
                        {"validation", s.validation[k]},
                        {"stalled", s.grown[k].ga.stalled}});
  json mean_curve = json::array();
  std::ostringstream out;
  out << "generation,mean_best,mean_mean,sessions\n";
  const auto curve = train::MeanCurve(s.grown);
  for (size_t g = 0; g < curve.size(); ++g) {
    mean_curve.push_back({{"generation", g}, {"best", curve[g].best}, {"mean", curve[g].mean}, {"sessions", curve[g].sessions}});
    out << g << "," << curve[g].best << "," << curve[g].mean << "," << curve[g].sessions << "\n";
  }
  *csv = out.str();
  json trials = json::array();
  for (size_t k = 0; k < s.trials.size(); ++k) {
    const auto& t = s.trials[k];
    trials.push_back({{"session", k}, {"lost_leader_events", t.lost_leader_events},
                      {"sibling_min_separation", std::isfinite(t.sibling_min_separation) ? t.sibling_min_separation : -1.0},
                      {"mean_distance", t.mean_distance}, {"contacts_after_settle", t.contacts}});
  }
  return {{"kind", "train-sim"}, {"task", cfg.task() == proto::SEEK ? "seek" : "follow"},
          {"population", p.base.ga.population}, {"generations", p.base.ga.generations},
          {"mutation_rate", p.base.ga.mutation_rate}, {"elite_fraction", p.base.ga.elite_fraction},
          {"collisions", p.base.task.sim.collisions}, {"sessions", sessions}, {"mean_curve", mean_curve},
          {"chosen_session", s.chosen}, {"formation_trials", trials}, {"validation_tests", p.validation_tests},
          {"validation", s.validation[static_cast<size_t>(s.chosen)]}, {"network", network_path},
          {"wall_seconds", wall}, {"threads", threads}};
}

}  // namespace

std::string ValidationText(const TrainOutcome& t) {
  if (t.cost_is_distance) return "mean distance " + Fixed(t.validation, 3) + " m";
  std::string kind = t.cost_kind;
  if (kind.ends_with(", m")) kind.resize(kind.size() - 3);
  return "cost " + Fixed(t.validation, 3) + " m (" + kind + ")";
}

TrainOutcome RunTrainSessions(const proto::TrainConfig& cfg, const config::Source& src, const std::string& out_dir,
                              const std::string& network_path, int threads, bool plot, bool quiet,
                              const proto::FormationConfig* formation_cfg, const config::Source* formation_src) {
  const train::SessionsParams params = SessionsFrom(cfg, src, formation_cfg, formation_src);
  ThreadPool pool(threads >= 0 ? threads : cfg.ga().threads());
  const bool tty = !quiet && isatty(STDERR_FILENO);
  const auto t0 = std::chrono::steady_clock::now();
  const train::Sessions s = train::GrowSessions(params, pool, [&](int k, const ga::GenerationStats& st) {
    if (tty)
      std::fprintf(stderr, "\rsession %d/%d  generation %3d/%d  best %.3f m  mean %.3f m   ", k + 1, params.sessions,
                   st.generation, params.base.ga.generations - 1, st.best, st.mean);
  });
  if (tty) std::fprintf(stderr, "\n");
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  namespace fs = std::filesystem;
  TrainOutcome out{s.best().best, s.validation[static_cast<size_t>(s.chosen)], train::CostKind(params.base.task),
                   train::CostIsDistance(params.base.task), {}, {}, {}, wall};
  for (const auto& g : s.grown) out.final_best.push_back(g.ga.best_score);
  const nn::Provenance prov = TrainProvenance(cfg, params, s);
  out.network_path = network_path.empty() ? (fs::path(out_dir) / "network.pb").string() : network_path;
  nn::SaveNetwork(out.network_path, out.network, prov);
  // The dissertation's own text format beside it, for people and for its tools.
  nn::SaveNetwork((fs::path(out_dir) / "network.txt").string(), out.network, prov, {1, 0});
  std::string csv;
  const nlohmann::json report = TrainReport(cfg, params, s, out.network_path, wall, pool.size(), &csv);
  out.report_path = (fs::path(out_dir) / "train.json").string();
  WriteJson(out.report_path, report);
  WriteFileAtomic((fs::path(out_dir) / "train.csv").string(), csv);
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
  cmd->add_option("--mutation-rate", o->mutation, "Per-gene mutation probability (the dissertation: 0.3)");
  cmd->add_option("--task", o->task, "follow or seek")->check(CLI::IsMember({"follow", "seek"}));
  cmd->add_option("--threads", o->threads, "Fitness threads (0 = all cores); results do not depend on it");
  cmd->add_option("-o,--out", o->out, "Report folder");
  cmd->add_option("--network-out", o->network, "Where to write the network (.pb, .txtpb or the dissertation's .txt); default OUT/network.pb");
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
        nlohmann::json j = {{"network", r.network_path},         {"report", r.report_path},
                            {"validation_cost", r.validation},      {"validation_cost_kind", r.cost_kind},
                            {"final_best", r.final_best},           {"wall_seconds", r.wall_seconds}};
        // Named a distance only when the cost is one (a seek task's is not).
        if (r.cost_is_distance) j["validation_mean_distance"] = r.validation;
        std::cout << j.dump(1) << "\n";
      } else {
        std::cout << "grew " << s.msg.train().sessions() << " session(s) in " << Fixed(r.wall_seconds, 2)
                  << " s; chosen network: " << ValidationText(r) << " over 50 fresh validation tests\n"
                  << "network: " << r.network_path << "\nreport:  " << r.report_path << " (+ train.csv, train.png)\n";
      }
      return 0;
    };
  });
}

}  // namespace shoal::cli
