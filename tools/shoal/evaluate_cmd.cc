// shoal evaluate: the two-lap test of §5.6 for one controller or several side
//   by side over many seeds (figs 5.12-5.20), or the front/back ambiguity
//   test (--ambiguity). The protocol is common/study's EvaluateSeeds.
//
// Nothing is written until every run has succeeded, so a bad controller or
// scenario leaves earlier reports as they were.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "common/base/atomic_file.h"
#include "common/control/make_controller.h"
#include "common/evaluate/ambiguity.h"
#include "common/evaluate/evaluate.h"
#include "common/learn/qlearning.h"
#include "common/study/study.h"
#include "tools/shoal/commands.h"
#include "tools/shoal/report.h"

namespace shoal::cli {
namespace {

using nlohmann::json;

// The metrics of one run, flat, as the table and the JSON show them.
json Metrics(const evaluate::EvaluationResult& r) {
  json turns = json::array();
  for (const auto& t : r.turns)
    turns.push_back({{"start_s", t.start}, {"max_distance_m", t.max_distance}, {"max_course_diff_deg", t.max_course_diff},
                     {"realign_s", t.realign < 0 ? json(nullptr) : json(t.realign)}});
  json j = {{"completed", r.completed},
            {"duration_s", r.duration},
            {"mean_distance_m", r.mean_distance},
            {"sd_distance_m", r.sd_distance},
            {"max_distance_m", r.max_distance},
            {"final_distance_m", r.final_distance},
            {"mean_abs_course_diff_deg", r.mean_abs_course_diff},
            {"max_abs_course_diff_deg", r.max_abs_course_diff},
            {"turn_reversals", r.turn_reversals},
            {"slope_reversals", r.slope_reversals},
            {"turn_reversals_per_min", r.turn_reversals_per_min},
            {"slope_reversals_per_min", r.slope_reversals_per_min},
            {"in_band_fraction", r.in_band_fraction},
            {"lost_leader_events", r.lost_events},
            {"mean_realign_s", r.mean_realign},
            {"turns_not_realigned", r.turns_not_realigned},
            {"turns", turns}};
  if (!r.mode_fractions.empty()) j["behavior_mode_fractions"] = r.mode_fractions;
  return j;
}

struct EvalOpts {
  std::string scenario, out = "reports/evaluate", course, set;
  std::vector<std::string> controllers;
  int seeds = 0;
  int64_t seed = -1;
  double noise = -1, left_gain = -1, right_gain = -1, offset = -1;
  bool ambiguity = false, json_out = false, no_plot = false;
  std::set<std::string> given;  // GivenOptions
};

std::string SimOverrides(const EvalOpts& o) {
  std::string s;
  if (o.given.count("--noise")) s += " sensor_noise: " + TextNumber(o.noise);
  if (o.given.count("--left-gain")) s += " left_gain: " + TextNumber(o.left_gain);
  if (o.given.count("--right-gain")) s += " right_gain: " + TextNumber(o.right_gain);
  if (o.given.count("--sensor-offset")) s += " sensor_offset_m: " + TextNumber(o.offset);
  return s.empty() ? "" : " sim {" + s + " }";
}

// The scenario's two-lap test with what the command line gave.
struct EvalSetup {
  evaluate::EvaluationParams params;
  control::ControllerSettings settings;
  int seeds = 0;
};

EvalSetup EvalFrom(const EvalOpts& o) {
  LoadedScenario s = LoadScenario(o.scenario);
  std::string f;
  if (!o.course.empty())
    f += " course: \"" + (config::IsCourseName(o.course) ? o.course : std::filesystem::absolute(o.course).string()) + "\"";
  if (o.given.count("--seeds")) f += " seeds: " + std::to_string(o.seeds);
  CheckSeed(o.given, o.seed);
  if (o.given.count("--seed")) f += " seed: " + std::to_string(o.seed);
  f += SimOverrides(o);
  if (!f.empty()) ApplyOverrides("evaluate {" + f + " }", &s);
  ApplyOverrides(o.set, &s);
  const proto::EvaluateConfig& cfg = s.msg.evaluate();
  const config::Source src = s.source->Nested(s.msg, "evaluate");
  EvalSetup e;
  e.params = config::ToEvaluationParams(cfg, src);
  e.settings = config::ToControllerSettings(cfg.controller(), src.Nested(cfg, "controller"));
  e.seeds = cfg.seeds();
  return e;
}

json Series(const evaluate::EvaluationResult& r, uint64_t seed) {
  json first = {{"seed", seed}, {"time_s", r.time}, {"distance_m", r.distance}, {"course_diff_deg", r.course_diff},
                {"leader", Points(r.leader_path)}, {"follower", Points(r.follower_path)}, {"turn_starts_s", json::array()}};
  for (const auto& t : r.turns) first["turn_starts_s"].push_back(t.start);
  return first;
}

// One controller over the seeds: its JSON run and its table row.
json EvaluateOne(const EvalSetup& e, const control::ControllerSpec& spec, std::vector<std::string>* row) {
  const auto body = control::BodyLimits::From(e.params.sim);
  const study::SeedRuns r = study::EvaluateSeeds(e.params, e.seeds, [&](uint64_t seed) {
    return control::MakeController(spec, body, e.params.sim.dt, e.settings, Rng::Derive(seed, 0x6374726cULL, 1));
  }, true);
  json per_seed = json::array();
  for (size_t k = 0; k < r.runs.size(); ++k) {
    json m = Metrics(r.runs[k]);
    m["seed"] = e.params.seed + k;
    per_seed.push_back(m);
  }
  const auto realign = r.realign();
  const json median = {{"mean_distance_m", r.mean_distance()}, {"max_distance_m", r.max_distance()},
                       {"mean_abs_course_diff_deg", r.course_diff()},
                       {"turn_reversals_per_min", r.turn_reversals_per_min()},
                       {"slope_reversals_per_min", r.slope_reversals_per_min()}, {"duration_s", r.duration()},
                       // Over the seeds on which some turn re-aligned, as the table; null if none did.
                       {"mean_realign_s", realign ? json(*realign) : json(nullptr)},
                       {"completed", r.completed}, {"turns_not_realigned_total", r.not_realigned},
                       {"lost_leader_events_total", r.lost}};
  *row = {spec.label(), std::to_string(e.seeds), std::to_string(r.completed), Fixed(r.mean_distance(), 2),
          Fixed(r.max_distance(), 2), Fixed(r.course_diff(), 2), Fixed(r.turn_reversals_per_min(), 1),
          Fixed(r.slope_reversals_per_min(), 1), realign ? Fixed(*realign, 2) : std::string("-"),
          std::to_string(r.not_realigned), std::to_string(r.lost)};
  return {{"controller", spec.label()}, {"kind", spec.kind}, {"network", spec.network_path}, {"median", median},
          {"per_seed", per_seed}, {"series", Series(r.runs[0], e.params.seed)}};
}

int RunEvaluate(const EvalOpts& o) {
  const EvalSetup e = EvalFrom(o);
  const auto specs = ParseControllers(o.controllers);
  std::vector<std::vector<std::string>> rows = {{"controller", "seeds", "completed", "mean dist [m]", "max dist [m]",
                                                 "mean |course diff| [deg]", "turn reversals/min",
                                                 "slope reversals/min", "re-align [s]", "not re-aligned", "lost leader"}};
  json runs = json::array();
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& spec : specs) runs.push_back(EvaluateOne(e, spec, &rows.emplace_back()));
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto& p = e.params;
  json report = {{"kind", "evaluate"}, {"course", p.course.name}, {"laps", p.course.laps}, {"seeds", e.seeds},
                 {"first_seed", p.seed}, {"sensor_noise", p.sim.sensor_noise}, {"left_gain", p.sim.left_gain},
                 {"right_gain", p.sim.right_gain}, {"sensor_offset_m", p.sim.sensor_offset},
                 {"oscillation_band_deg", p.oscillation_band_deg}, {"align_deg", p.align_deg},
                 {"wall_seconds", wall}, {"created_utc", NowUtc()}, {"runs", runs}};
  const std::string path = (std::filesystem::path(o.out) / "evaluate.json").string();
  WriteJson(path, report);
  if (!o.no_plot) Plot("plot_evaluate.py", path, (std::filesystem::path(o.out) / "evaluate").string());
  if (o.json_out) {
    for (auto& r : report["runs"]) r.erase("series");
    std::cout << report.dump(1) << "\n";
    return 0;
  }
  std::cout << "two-lap test on course '" << p.course.name << "', " << e.seeds << " seed(s) from " << p.seed
            << ", sensor noise " << p.sim.sensor_noise << " (medians over seeds; reversals counted within "
            << p.oscillation_band_deg << " deg of zero course difference)\n";
  PrintTable(rows);
  std::cout << "report: " << path << (o.no_plot ? "" : " (+ evaluate_distance.png, evaluate_course.png, evaluate_paths.png)")
            << "; " << Fixed(wall, 2) << " s for " << specs.size() * static_cast<size_t>(e.seeds) << " evaluations\n";
  return 0;
}

int RunAmbiguityCmd(const EvalOpts& o) {
  for (const char* flag : {"--seeds", "--course"})
    if (o.given.count(flag))
      throw std::invalid_argument(std::string(flag) + ": not used by --ambiguity (one run per source speed; "
                                  "its settings are the scenario's ambiguity { } section)");
  CheckSeed(o.given, o.seed);
  LoadedScenario s = LoadScenario(o.scenario);
  std::string f = SimOverrides(o);
  if (o.given.count("--seed")) f += " seed: " + std::to_string(o.seed);
  if (!f.empty()) ApplyOverrides("ambiguity {" + f + " }", &s);
  ApplyOverrides(o.set, &s);
  const proto::AmbiguityConfig& cfg = s.msg.ambiguity();
  const config::Source src = s.source->Nested(s.msg, "ambiguity");
  const evaluate::AmbiguityParams params = config::ToAmbiguityParams(cfg, src);
  const control::ControllerSettings settings = config::ToControllerSettings(cfg.controller(), src.Nested(cfg, "controller"));
  const auto specs = ParseControllers(o.controllers);
  const auto body = control::BodyLimits::From(params.sim);
  std::vector<std::vector<std::string>> rows = {
      {"controller", "source speed [m/s]", "turned before the pass [deg]", "off over the last " + Fixed(params.symmetric_m, 1) + " m [deg]", "followed",
       "after the pass [s]", "facing off by at the end [deg]", "resolved"}};
  json runs = json::array();
  for (const auto& spec : specs) {
    const auto results = evaluate::RunAmbiguity(params, [&] {
      return control::MakeController(spec, body, params.sim.dt, settings, Rng::Derive(params.seed, 0x6374726cULL, 1));
    });
    for (const auto& r : results) {
      runs.push_back({{"controller", spec.label()}, {"speed_mps", r.speed}, {"pass_s", r.pass_time},
                      {"turned_before_pass_deg", r.turned_before_pass_deg},
                      {"approach_off_deg", r.approach_off_deg}, {"symmetric", r.symmetric},
                      {"followed", r.followed}, {"resolved", r.resolved()},
                      {"follow_delay_s", r.followed ? json(r.follow_delay) : json(nullptr)},
                      {"final_bearing_deg", r.final_bearing_deg}});
      rows.push_back({spec.label(), Fixed(r.speed, 2), Fixed(r.turned_before_pass_deg, 1), Fixed(r.approach_off_deg, 1),
                      r.followed ? "yes" : "no", r.followed ? Fixed(r.follow_delay, 2) : "-", Fixed(r.final_bearing_deg, 1),
                      !r.symmetric ? "- (lopsided pass)" : r.resolved() ? "yes" : "no"});
    }
  }
  json report = {{"kind", "ambiguity"}, {"start_distance_m", params.start_distance}, {"run_past_m", params.run_past},
                 {"follow_deg", params.follow_deg}, {"symmetric_deg", params.symmetric_deg},
                 {"symmetric_m", params.symmetric_m}, {"ear_line_m", evaluate::EarLine(params.sim)},
                 {"warm_up_s", params.warm_up}, {"created_utc", NowUtc()}, {"runs", runs}};
  const std::string path = (std::filesystem::path(o.out) / "ambiguity.json").string();
  WriteJson(path, report);
  if (o.json_out) {
    std::cout << report.dump(1) << "\n";
  } else {
    std::cout << "front/back ambiguity: the robot turns but cannot move; the source drives at the middle of its front "
              << "from " << params.start_distance << " m and on " << params.run_past << " m past it\n";
    PrintTable(rows);
    std::cout << "report: " << path << "\n";
  }
  return 0;
}

}  // namespace

std::vector<control::ControllerSpec> ParseControllers(const std::vector<std::string>& names) {
  if (names.empty())
    throw std::runtime_error(std::string("give --controller (or --compare) with one or more of ") +
                             control::ControllerKinds() + " or qtable:FILE");
  std::vector<control::ControllerSpec> out;
  for (const auto& n : names) out.push_back(learn::ParseController(n));
  return out;
}

void AddEvaluate(CLI::App& app, RunFn* run) {
  auto* cmd = app.add_subcommand("evaluate", "The two-lap test of §5.6 for one or several controllers (figs 5.12-5.20)");
  auto o = std::make_shared<EvalOpts>();
  cmd->add_option("--scenario", o->scenario, "Scenario file (its evaluate { } / ambiguity { } sections); default built in");
  cmd->add_option("--controller,--compare", o->controllers,
                  std::string("Controllers to judge side by side: ") + control::ControllerKinds())
      ->expected(1, -1);
  cmd->add_option("--course", o->course, "Course: a built-in name (two_lap) or a course file");
  cmd->add_option("--seeds", o->seeds, "Seeds per controller (default " + std::to_string(proto::EvaluateConfig::default_instance().seeds()) + ")");
  cmd->add_option("--seed", o->seed, "First seed");
  cmd->add_option("--noise", o->noise, "Relative sensor noise (s.d.)");
  cmd->add_option("--left-gain", o->left_gain, "Left microphone gain");
  cmd->add_option("--right-gain", o->right_gain, "Right microphone gain");
  cmd->add_option("--sensor-offset", o->offset, "Ears' distance from the robot's centre [m]");
  cmd->add_option("--set", o->set, "Scenario overrides in text format, e.g. 'evaluate { align_deg: 5 }'");
  cmd->add_flag("--ambiguity", o->ambiguity, "Run the front/back ambiguity test (§5.6) instead of the two laps");
  cmd->add_option("-o,--out", o->out, "Report folder");
  cmd->add_flag("--json", o->json_out, "Print the summary as JSON");
  cmd->add_flag("--no-plot", o->no_plot, "Skip the PNG plots");
  cmd->callback([o, run, cmd] {
    o->given = GivenOptions(*cmd);
    *run = [o] { return o->ambiguity ? RunAmbiguityCmd(*o) : RunEvaluate(*o); };
  });
}

}  // namespace shoal::cli
