// shoal observe: a robot with its graph observer (common/observer) in the
//   simulator. Given a MEMORY, the observer is built from it and rides along
//   the two-lap test of a controller, escaping traps when it is stuck; the
//   surprise rate, the progress and the clusters visited are printed and
//   plotted. With --study detection it runs the changing-environment
//   experiment instead: the observer's surprise rule against the
//   deliberator's goal-metric rule, set to the same false-alarm rate.
//
// Nothing is written until every run has succeeded.
#include <filesystem>
#include <iostream>

#include "common/base/atomic_file.h"
#include "common/control/make_controller.h"
#include "common/evaluate/evaluate.h"
#include "common/evaluate/explore.h"
#include "common/learn/qlearning.h"
#include "common/memory/memory_file.h"
#include "common/observer/observe.h"
#include "common/study/observer_studies.h"
#include "tools/shoal/commands.h"
#include "tools/shoal/report.h"

namespace shoal::cli {
namespace {

using nlohmann::json;

struct ObserveOpts {
  std::string memory, scenario, out = "reports/observe", controller = "classic", course, set, study, network;
  int64_t seed = -1;
  int seeds = 10, calibration_seeds = 20, false_alarms = 0;
  bool no_calibrate_goal = false;
  double left_gain = -1, noise = -1, threshold = -1;
  int situation_length = 0, goal_cluster = -1;
  double log_intensity = 0;
  bool no_escape = false, no_postulate = false, no_plot = false, json_out = false;
  observer::ObserverParams observer;
  std::set<std::string> given;
};

observer::ObserverParams ObserverFrom(const ObserveOpts& o) {
  observer::ObserverParams p = o.observer;
  if (o.given.count("--threshold")) {
    if (!(o.threshold > 0 && o.threshold < 1))
      throw std::invalid_argument("--threshold " + TextNumber(o.threshold) + ": expected 0 < rate < 1");
    p.surprise_threshold = o.threshold;
  }
  if (o.no_escape) p.escape = false;
  if (o.no_postulate) p.mirror = p.interpolate = p.extrapolate = false;
  p.Validate();
  return p;
}

learn::ClusterGraphParams GraphFrom(const ObserveOpts& o) {
  learn::ClusterGraphParams g = observer::DefaultGraphParams();
  if (o.given.count("--situation-length")) g.situation_length = o.situation_length;
  if (o.given.count("--log-intensity")) g.log_intensity_decades = o.log_intensity;
  if (o.given.count("--goal-cluster")) g.goal_cluster = o.goal_cluster;
  g.Validate();
  return g;
}

// Every 5th tick of the run (0.1 s at 50 Hz): what the plots draw.
struct Series {
  std::vector<double> time, rate, confidence;
  std::vector<int> cluster, progress;
  std::vector<int> escaping;
  void Add(double t, const observer::Observation& o) {
    time.push_back(t);
    rate.push_back(o.surprise_rate);
    confidence.push_back(o.confidence);
    cluster.push_back(o.cluster);
    progress.push_back(o.progress);
    escaping.push_back(o.escaping ? 1 : 0);
  }
  json Json() const {
    return {{"time_s", time}, {"surprise_rate", rate}, {"confidence", confidence}, {"cluster", cluster},
            {"progress", progress}, {"escaping", escaping}};
  }
};

json CountsJson(const observer::ObserverCounts& c) {
  return {{"ticks", c.ticks}, {"unknown", c.unknown}, {"checked", c.checked}, {"departed", c.departed},
          {"unpredicted", c.unpredicted}, {"stuck", c.stuck}, {"escapes_gained", c.escapes_gained},
          {"escapes_timed_out", c.escapes_timed_out}, {"confirmed", c.confirmed}, {"discarded", c.discarded}};
}

// A memory file for a run stepped every `dt` s.
memory::MemoryFile LoadFor(const std::string& path, double dt) {
  memory::MemoryFile m = memory::LoadMemory(path);
  if (std::abs(m.header.dt - dt) > 1e-12)
    throw std::invalid_argument(path + ": recorded at dt " + std::to_string(m.header.dt) + " s; the run steps " +
                                std::to_string(dt) + " s");
  return m;
}

// The two-lap test's settings, from the scenario and the flags that override it.
LoadedScenario ObserveScenario(const ObserveOpts& o) {
  LoadedScenario s = LoadScenario(o.scenario);
  std::string f;
  if (!o.course.empty())
    f += " course: \"" + (config::IsCourseName(o.course) ? o.course : std::filesystem::absolute(o.course).string()) + "\"";
  CheckSeed(o.given, o.seed);
  if (o.given.count("--seed")) f += " seed: " + std::to_string(o.seed);
  std::string sim;
  if (o.given.count("--noise")) sim += " sensor_noise: " + TextNumber(o.noise);
  if (o.given.count("--left-gain")) sim += " left_gain: " + TextNumber(o.left_gain);
  if (!sim.empty()) f += " sim {" + sim + " }";
  if (!f.empty()) ApplyOverrides("evaluate {" + f + " }", &s);
  ApplyOverrides(o.set, &s);
  return s;
}

// What one observed run saw, besides the evaluation.
struct Observed {
  size_t clusters = 0, postulated = 0;  // as built
  uint64_t surprised_ticks = 0, escape_ticks = 0;
  Series series;
};

json ObserveJson(const ObserveOpts& o, const memory::MemoryFile& m, const std::string& controller,
                 const evaluate::EvaluationParams& ep, const learn::ClusterGraphParams& gp,
                 const observer::ObserverParams& op, const observer::GraphObserver& obs, const Observed& seen,
                 const evaluate::EvaluationResult& r) {
  const auto& c = obs.counts();
  return {{"kind", "observe"},
          {"memory", o.memory},
          {"memory_pairs", m.pairs.size()},
          {"controller", controller},
          {"course", ep.course.name},
          {"seed", ep.seed},
          {"sensor_noise", ep.sim.sensor_noise},
          {"left_gain", ep.sim.left_gain},
          {"situation_length", gp.situation_length},
          {"surprise_threshold", op.surprise_threshold},
          {"clusters_experienced", seen.clusters},
          {"clusters_postulated", seen.postulated},
          {"counts", CountsJson(c)},
          {"surprised_fraction", c.ticks ? static_cast<double>(seen.surprised_ticks) / static_cast<double>(c.ticks) : 0},
          {"escape_ticks", seen.escape_ticks},
          {"two_lap", {{"completed", r.completed}, {"duration_s", r.duration}, {"mean_distance_m", r.mean_distance},
                       {"max_distance_m", r.max_distance}, {"lost_leader_events", r.lost_events},
                       {"turn_reversals_per_min", r.turn_reversals_per_min}}},
          {"series", seen.series.Json()},
          {"graph", json::parse(obs.Json())},
          {"created_utc", NowUtc()}};
}

void PrintObserve(const ObserveOpts& o, const memory::MemoryFile& m, const std::string& controller,
                  const evaluate::EvaluationParams& ep, const learn::ClusterGraphParams& gp,
                  const observer::ObserverParams& op, const observer::ObserverCounts& c, const Observed& seen,
                  const evaluate::EvaluationResult& r, const std::string& path) {
  auto pct = [](uint64_t a, uint64_t b) { return b ? Fixed(100.0 * static_cast<double>(a) / static_cast<double>(b), 1) : "0"; };
  std::cout << "observer of " << o.memory << " (" << m.pairs.size() << " pairs): " << seen.clusters << " clusters of "
            << gp.situation_length << " pairs, " << seen.postulated << " postulated\n"
            << "two-lap run of " << controller << " on '" << ep.course.name << "', seed " << ep.seed << ", noise "
            << ep.sim.sensor_noise << ", left gain " << ep.sim.left_gain << ": " << Fixed(r.duration, 1) << " s, mean distance "
            << Fixed(r.mean_distance, 2) << " m, " << r.lost_events << " lost-leader events\n"
            << "  located: " << pct(c.ticks - c.unknown, c.ticks) << " % of ticks; predictions checked " << c.checked
            << ", departed " << c.departed << " (" << pct(c.departed, c.checked) << " %); surprised (rate > "
            << op.surprise_threshold << ") " << pct(seen.surprised_ticks, c.ticks) << " % of ticks\n"
            << "  stuck " << c.stuck << " times: escapes gained " << c.escapes_gained << ", timed out " << c.escapes_timed_out
            << " (" << Fixed(static_cast<double>(seen.escape_ticks) * ep.sim.dt, 1) << " s driven by the observer)\n"
            << "  postulated clusters met: confirmed " << c.confirmed << ", discarded " << c.discarded << "\n"
            << "report: " << path << (o.no_plot ? "" : " (+ observe_timeline.png, observe_graph.png)") << "\n";
}

int RunObserve(const ObserveOpts& o) {
  if (o.memory.empty()) throw std::invalid_argument("give a MEMORY file (or --study detection)");
  const memory::MemoryFile m = memory::LoadMemory(o.memory);
  const observer::ObserverParams op = ObserverFrom(o);
  const learn::ClusterGraphParams gp = GraphFrom(o);
  const LoadedScenario s = ObserveScenario(o);
  const config::Source src = s.source->Nested(s.msg, "evaluate");
  evaluate::EvaluationParams ep = config::ToEvaluationParams(s.msg.evaluate(), src);
  const control::ControllerSettings settings =
      config::ToControllerSettings(s.msg.evaluate().controller(), src.Nested(s.msg.evaluate(), "controller"));
  if (std::abs(m.header.dt - ep.sim.dt) > 1e-12)
    throw std::invalid_argument(o.memory + ": recorded at dt " + std::to_string(m.header.dt) + " s; the scenario steps " +
                                std::to_string(ep.sim.dt) + " s");
  observer::GraphObserver obs = observer::GraphObserver::FromMemoryOf(o.memory, m.pairs, gp, op, ep.sim.dt);
  Observed seen;
  seen.clusters = obs.experienced();
  seen.postulated = obs.postulated();
  const auto spec = learn::ParseController(o.controller);
  const auto body = control::BodyLimits::From(ep.sim);
  observer::ObservedController robot(
      control::MakeController(spec, body, ep.sim.dt, settings, Rng::Derive(ep.seed, 0x6374726cULL, 1)), body, op.escape);
  robot.set_observer(&obs);
  robot.on_pair = [&](const memory::SensorActionPair& q, const observer::Observation* ob) {
    seen.surprised_ticks += ob->surprised;
    if (q.tick % 5 == 0) seen.series.Add(static_cast<double>(q.tick) * ep.sim.dt, *ob);
  };
  const evaluate::EvaluationResult r = evaluate::Evaluate(ep, robot);
  seen.escape_ticks = robot.taken_over();
  json report = ObserveJson(o, m, spec.label(), ep, gp, op, obs, seen, r);
  const std::string path = (std::filesystem::path(o.out) / "observe.json").string();
  WriteJson(path, report);
  if (!o.no_plot) Plot("plot_observe.py", path, (std::filesystem::path(o.out) / "observe").string());
  if (o.json_out) {
    report.erase("series");
    report.erase("graph");
    std::cout << report.dump(1) << "\n";
    return 0;
  }
  PrintObserve(o, m, spec.label(), ep, gp, op, obs.counts(), seen, r, path);
  return 0;
}

std::string Coding(const learn::ClusterGraphParams& g) {
  return g.log_intensity_decades > 0 ? "on a log scale of " + Fixed(g.log_intensity_decades, 1) + " decades"
                                     : std::string("linear");
}

std::string Delay(const std::optional<double>& d) { return d ? Fixed(*d, 2) : std::string("never"); }

observer::DetectionParams DetectionFrom(const ObserveOpts& o, const std::string& scenario, const LoadedScenario& s) {
  if (!s.msg.has_formation()) throw std::invalid_argument(scenario + ": --study detection needs a formation { } section");
  const config::Source src = s.source->Nested(s.msg, "formation");
  observer::DetectionParams p;
  p.formation = config::ToFormationParams(s.msg.formation(), src);
  p.observer = ObserverFrom(o);
  p.graph = GraphFrom(o);
  if (p.formation.events.empty())
    throw std::invalid_argument(scenario + ": formation { events { } } is empty: the experiment needs a fault");
  p.robot = p.formation.events.front().robot;
  if (s.msg.has_anytime()) p.goal = config::ToDeliberatorParams(s.msg.anytime(), s.source->Nested(s.msg, "anytime"));
  return p;  // checked by the study, once the leader plan and the controllers are read
}

json DetectionRunJson(const observer::DetectionRun& fr, const observer::DetectionRun& qr) {
  return {{"seed", fr.seed}, {"clusters", fr.clusters}, {"postulated", fr.postulated},
          {"goal_delay_s", fr.goal_delay_s ? json(*fr.goal_delay_s) : json(nullptr)},
          {"surprise_delay_s", fr.surprise_delay_s ? json(*fr.surprise_delay_s) : json(nullptr)},
          {"false_alarms_before_fault", {{"goal", fr.goal_alarms_before}, {"surprise", fr.surprise_alarms_before}}},
          {"no_fault_false_alarms", {{"goal", qr.goal_alarm_ticks.size()}, {"surprise", qr.surprise_alarms_before}}},
          {"max_surprise_no_fault", qr.max_surprise_before}, {"max_surprise_after_fault", fr.max_surprise_after}};
}

std::vector<std::string> DetectionRow(const observer::DetectionRun& fr, const observer::DetectionRun& qr) {
  const std::string lead =
      fr.goal_delay_s && fr.surprise_delay_s ? Fixed(*fr.goal_delay_s - *fr.surprise_delay_s, 2) : "-";
  return {std::to_string(fr.seed), std::to_string(fr.clusters), Delay(fr.goal_delay_s), Delay(fr.surprise_delay_s), lead,
          std::to_string(fr.goal_alarms_before) + " / " + std::to_string(fr.surprise_alarms_before),
          std::to_string(qr.goal_alarm_ticks.size()) + " / " + std::to_string(qr.surprise_alarms_before)};
}

json DetectionJson(const ObserveOpts& o, const std::string& scenario, const std::string& network,
                   const observer::DetectionParams& p, const study::DetectionStudy& d) {
  json runs = json::array();
  for (size_t k = 0; k < d.faulty.size(); ++k) runs.push_back(DetectionRunJson(d.faulty[k], d.quiet[k]));
  return {{"kind", "observe_detection"}, {"scenario", scenario}, {"network", network}, {"robot", p.robot},
          {"fault_at_s", d.faulty.empty() ? 0 : d.faulty.front().fault_at_s}, {"build_at_s", p.build_at_s},
          {"memory_from_s", p.memory_from_s}, {"counted_from_s", p.build_at_s + p.count_after_build_s},
          {"threshold", d.threshold}, {"threshold_calibrated", !o.given.count("--threshold")},
          {"goal_low_fraction", d.low_fraction}, {"goal_low_fraction_default", d.default_low_fraction},
          {"goal_calibrated", !o.no_calibrate_goal},
          {"calibration", {{"seeds", o.calibration_seeds}, {"first_seed", d.calibration_first},
                           {"allowed_alarms", o.false_alarms}, {"goal_alarms", d.calibration_goal_alarms},
                           {"surprise_alarms", d.calibration_surprise_alarms}}},
          {"situation_length", p.graph.situation_length}, {"surprise_s", p.observer.surprise_s},
          {"log_intensity_decades", p.graph.log_intensity_decades},
          {"surprise_first", d.surprise_first}, {"goal_first", d.goal_first},
          {"median_lead_s", d.leads.empty() ? json(nullptr) : json(Median(d.leads))},
          {"no_fault_false_alarms", {{"goal", d.quiet_goal_alarms}, {"surprise", d.quiet_surprise_alarms},
                                     {"window_s_per_run", d.window_s}}},
          {"runs", runs}, {"created_utc", NowUtc()}};
}

void PrintDetection(const ObserveOpts& o, const std::string& scenario, const observer::DetectionParams& p,
                    const study::DetectionStudy& d, const std::string& path) {
  std::cout << "changing environment (" << scenario << "): robot " << p.robot << "'s fault at "
            << Fixed(d.faulty.empty() ? 0 : d.faulty.front().fault_at_s, 1) << " s; observer built at " << p.build_at_s
            << " s from its memory since " << p.memory_from_s << " s (" << p.graph.situation_length << "-pair situations, I "
            << Coding(p.graph) << "); alarms counted from " << p.build_at_s + p.count_after_build_s << " s\n"
            << "calibrated on " << o.calibration_seeds << " seeds from " << d.calibration_first << " without a fault, at most "
            << o.false_alarms << " alarm(s) over them: goal rule low_fraction " << Fixed(d.low_fraction, 3)
            << (o.no_calibrate_goal ? " (its default, not calibrated)" : " (default " + Fixed(d.default_low_fraction, 2) + ")")
            << ", " << d.calibration_goal_alarms << " alarm(s); surprise threshold " << Fixed(d.threshold, 4)
            << (o.given.count("--threshold") ? " (given)" : "") << ", " << d.calibration_surprise_alarms << " alarm(s)\n";
  std::vector<std::vector<std::string>> rows = {{"seed", "clusters", "goal rule: delay [s]", "surprise: delay [s]",
                                                 "surprise first by [s]", "false alarms before the fault (goal / surprise)",
                                                 "no fault: false alarms (goal / surprise)"}};
  for (size_t k = 0; k < d.faulty.size(); ++k) rows.push_back(DetectionRow(d.faulty[k], d.quiet[k]));
  PrintTable(rows);
  std::cout << "surprise first on " << d.surprise_first << " of " << d.faulty.size() << " seeds, the goal rule first on "
            << d.goal_first << "; median lead " << (d.leads.empty() ? std::string("-") : Fixed(Median(d.leads), 2))
            << " s; false alarms without a fault: goal " << d.quiet_goal_alarms << ", surprise " << d.quiet_surprise_alarms
            << " (over " << d.faulty.size() << " x " << Fixed(d.window_s, 0) << " s)\nreport: " << path << "\n";
}

int RunDetectionStudy(const ObserveOpts& o) {
  if (!o.memory.empty())
    throw std::invalid_argument("--study detection: takes no MEMORY (the watched robot builds its observer from its own run)");
  const std::string scenario = o.scenario.empty() ? DataFile("config/scenarios/changing_environment.txtpb") : o.scenario;
  LoadedScenario s = LoadScenario(scenario);
  ApplyOverrides(o.set, &s);
  const observer::DetectionParams p = DetectionFrom(o, scenario, s);
  const config::Source src = s.source->Nested(s.msg, "formation");
  const sim::LeaderPlan plan = config::ToLeaderPlan(s.msg.formation(), src);
  const control::ControllerSettings settings =
      config::ToControllerSettings(s.msg.formation().controller(), src.Nested(s.msg.formation(), "controller"));
  const std::string network = o.network.empty() ? DataFile("data/follower.txtpb") : o.network;
  const auto spec = learn::ParseController("network:" + network);
  const auto body = control::BodyLimits::From(p.formation.sim);
  auto factory = [&](uint64_t seed) {
    return [&, seed](int robot) -> std::unique_ptr<control::Controller> {
      return control::MakeController(spec, body, p.formation.sim.dt, settings, Rng::Derive(seed, 0x6374726cULL, robot));
    };
  };
  study::DetectionStudyParams sp;
  sp.first_seed = o.given.count("--seed") ? static_cast<uint64_t>(o.seed) : 1;
  sp.seeds = o.seeds;
  sp.calibration_seeds = o.calibration_seeds;
  sp.false_alarms = o.false_alarms;
  sp.calibrate_goal = !o.no_calibrate_goal;
  if (o.given.count("--threshold")) sp.threshold = o.threshold;
  const study::DetectionStudy d = study::RunDetectionStudy(p, plan, factory, sp);
  const json report = DetectionJson(o, scenario, network, p, d);
  const std::string path = (std::filesystem::path(o.out) / "detection.json").string();
  WriteJson(path, report);
  if (o.json_out)
    std::cout << report.dump(1) << "\n";
  else
    PrintDetection(o, scenario, p, d, path);
  return 0;
}

// The observer studies' common settings: the observer, its graph, the
// seeds, and (where the study takes one) the MEMORY given for every seed.
study::ObserverStudyParams StudyFrom(const ObserveOpts& o, const observer::ObserverParams& op,
                                     const learn::ClusterGraphParams& gp, double dt, bool takes_memory = true) {
  study::ObserverStudyParams sp;
  sp.observer = op;
  sp.graph = gp;
  sp.first_seed = o.given.count("--seed") ? static_cast<uint64_t>(o.seed) : 1;
  sp.seeds = o.seeds;
  if (takes_memory && !o.memory.empty()) {
    sp.memory = LoadFor(o.memory, dt).pairs;
    sp.memory_name = o.memory;
  }
  return sp;
}

json TrapJson(const observer::TrapParams& tp, const study::ObserverStudyParams& sp, const study::TrapStudy& t) {
  json runs = json::array();
  for (const auto& r : t.runs)
    runs.push_back({{"seed", r.seed}, {"clusters", r.clusters}, {"greedy_escaped", r.greedy.escaped},
                    {"greedy_time_s", r.greedy.time_s}, {"greedy_min_distance_m", r.greedy.min_distance},
                    {"observer_escaped", r.guided.escaped}, {"observer_time_s", r.guided.time_s},
                    {"observer_min_distance_m", r.guided.min_distance}, {"counts", CountsJson(r.guided.counts)},
                    {"observer_drove_s", static_cast<double>(r.guided.observer_ticks) * tp.sim.dt}});
  return {{"kind", "observe_traps"}, {"trap", "source behind"}, {"seconds", tp.seconds},
          {"start_distance_m", tp.start_distance}, {"heading_jitter_deg", tp.heading_jitter_deg},
          {"reach_m", tp.reach_m}, {"sensor_noise", tp.sim.sensor_noise}, {"stuck_s", sp.observer.stuck_s},
          {"log_intensity_decades", sp.graph.log_intensity_decades},
          {"memory", sp.memory ? sp.memory_name : std::string("purposeful, 100 s, the run's seed")},
          {"greedy_escaped", t.greedy_escaped}, {"observer_escaped", t.guided_escaped},
          {"observer_median_time_s", t.guided_times_s.empty() ? json(nullptr) : json(Median(t.guided_times_s))},
          {"runs", runs}, {"created_utc", NowUtc()}};
}

void PrintTraps(const observer::TrapParams& tp, const study::ObserverStudyParams& sp, const study::TrapStudy& t,
                const std::string& path) {
  std::cout << "trap: a stationary leader " << tp.start_distance << " m straight behind, the follower facing away within "
            << tp.heading_jitter_deg << " deg; escaped = within " << tp.reach_m << " m in " << tp.seconds << " s; graph of "
            << sp.graph.situation_length << "-pair situations, I " << Coding(sp.graph) << ", stuck after "
            << sp.observer.stuck_s << " s\n";
  std::vector<std::vector<std::string>> rows = {{"seed", "clusters", "greedy: escaped", "greedy: closest [m]",
                                                 "observer: escaped", "observer: time [s]", "stuck",
                                                 "escapes gained / timed out", "observer drove [s]"}};
  for (const auto& r : t.runs)
    rows.push_back({std::to_string(r.seed), std::to_string(r.clusters), r.greedy.escaped ? "yes" : "no",
                    Fixed(r.greedy.min_distance, 2), r.guided.escaped ? "yes" : "no",
                    r.guided.escaped ? Fixed(r.guided.time_s, 1) : "-", std::to_string(r.guided.counts.stuck),
                    std::to_string(r.guided.counts.escapes_gained) + " / " +
                        std::to_string(r.guided.counts.escapes_timed_out),
                    Fixed(static_cast<double>(r.guided.observer_ticks) * tp.sim.dt, 1)});
  PrintTable(rows);
  std::cout << "escaped: classic logic " << t.greedy_escaped << " of " << sp.seeds << ", with its observer "
            << t.guided_escaped << " of " << sp.seeds << " (median "
            << (t.guided_times_s.empty() ? std::string("-") : Fixed(Median(t.guided_times_s), 1)) << " s)\nreport: "
            << path << "\n";
}

// The source-behind trap: classic logic alone against classic logic with its
// observer, over seeds; each seed's observer is built from a purposeful memory
// of its own (or from MEMORY for every seed).
int RunTrapStudy(const ObserveOpts& o) {
  CheckSeed(o.given, o.seed);
  const observer::ObserverParams op = ObserverFrom(o);
  learn::ClusterGraphParams gp = GraphFrom(o);
  // Far from the leader every quiet situation is alike in I over the loudest:
  // the trap needs the log scale (linear: no seed is ever found stuck).
  if (!o.given.count("--log-intensity")) gp.log_intensity_decades = 3;
  observer::TrapParams tp;
  if (o.given.count("--noise")) tp.sim.sensor_noise = o.noise;
  const study::ObserverStudyParams sp = StudyFrom(o, op, gp, tp.sim.dt);
  const study::TrapStudy t = study::RunTrapStudy(tp, sp);
  const json report = TrapJson(tp, sp, t);
  const std::string path = (std::filesystem::path(o.out) / "traps.json").string();
  WriteJson(path, report);
  if (o.json_out)
    std::cout << report.dump(1) << "\n";
  else
    PrintTraps(tp, sp, t, path);
  return 0;
}

std::vector<std::string> WallRow(const study::WallSeed& w) {
  std::vector<std::string> row = {std::to_string(w.seed), Fixed(1 - w.open.max_y, 2), w.greedy.crossed ? "yes" : "no",
                                  Fixed(w.greedy.max_y, 2)};
  if (!w.guided) {
    row.insert(row.end(), {"no graph: " + w.no_graph, "-", "-", "-", "-"});
    return row;
  }
  const study::WallRun& g = *w.guided;
  row.insert(row.end(), {g.crossed ? "yes" : "no", Fixed(g.max_y, 2), std::to_string(g.counts.stuck),
                         std::to_string(g.counts.departed) + " / " + std::to_string(g.counts.unknown),
                         Fixed(static_cast<double>(g.drove) * 0.02, 1)});
  return row;
}

// The wall trap of the acoustic rendering mode (fig 4.5): a leader driving
// straight 1 m beside a reflecting wall; the echo makes the follower's near
// ear louder and draws it toward the wall. The observer is built from the
// same follower's own memory of the same drive in the open.
int RunWallStudy(const ObserveOpts& o) {
  CheckSeed(o.given, o.seed);
  const observer::ObserverParams op = ObserverFrom(o);
  const study::ObserverStudyParams sp = StudyFrom(o, op, GraphFrom(o), 0.02);
  const study::WallStudy w = study::RunWallStudy(sp);
  std::vector<std::vector<std::string>> rows = {{"seed", "open: closest to wall [m]", "greedy: reached the wall",
                                                 "greedy: max y [m]", "observer: reached the wall", "observer: max y [m]",
                                                 "stuck", "departed / unknown", "observer drove [s]"}};
  json runs = json::array();
  for (const auto& r : w.runs) {
    rows.push_back(WallRow(r));
    if (!r.guided) continue;
    runs.push_back({{"seed", r.seed}, {"greedy_reached_wall", r.greedy.crossed}, {"greedy_max_y_m", r.greedy.max_y},
                    {"observer_reached_wall", r.guided->crossed}, {"observer_max_y_m", r.guided->max_y},
                    {"counts", CountsJson(r.guided->counts)},
                    {"observer_drove_s", static_cast<double>(r.guided->drove) * 0.02}});
  }
  const std::string memory = sp.memory ? sp.memory_name : std::string("its own drive in the open");
  json report = {{"kind", "observe_wall"}, {"wall_m", 1.0}, {"seconds", 30}, {"memory", memory},
                 {"log_intensity_decades", sp.graph.log_intensity_decades}, {"greedy_reached_wall", w.greedy_reached},
                 {"observer_reached_wall", w.guided_reached}, {"runs", runs}, {"created_utc", NowUtc()}};
  const std::string path = (std::filesystem::path(o.out) / "wall.json").string();
  WriteJson(path, report);
  std::cout << "trap: a reflecting wall 1 m beside a leader driving straight (acoustic rendering); the follower's observer "
               "built from " << memory << "; I " << Coding(sp.graph) << "\n";
  PrintTable(rows);
  std::cout << "reached the wall: classic logic " << w.greedy_reached << " of " << o.seeds << ", with its observer "
            << w.guided_reached << "\nreport: " << path << "\n";
  return 0;
}

json PostulateJson(const study::PostulateRow& r, int seeds) {
  const auto med = [](const std::vector<double>& x) { return x.empty() ? json(nullptr) : json(Median(x)); };
  return {{"memory", r.memory}, {"postulates", r.postulates}, {"held", r.held}, {"seeds", seeds},
          {"no_graph", r.no_graph}, {"median_mean_distance_m", med(r.mean_distance)},
          {"median_turn_reversals_per_min", med(r.turn_reversals_per_min)},
          {"median_ticks_on_postulated", med(r.ticks_on_postulated)}};
}

// Postulated situations against missing memory: a follower driven by its
// graph alone (observer::GraphController) on the two-lap test, from
// purposeful memories whole, without their right turns, and without their
// louder half (never near the source), each with and without postulates.
int RunPostulateStudy(const ObserveOpts& o) {
  CheckSeed(o.given, o.seed);
  LoadedScenario s = LoadScenario(o.scenario);
  ApplyOverrides(o.set, &s);
  const config::Source src = s.source->Nested(s.msg, "evaluate");
  evaluate::EvaluationParams ep = config::ToEvaluationParams(s.msg.evaluate(), src);
  ep.record = false;
  // Each seed's own purposeful memory, cut.
  const learn::ClusterGraphParams gp = GraphFrom(o);
  const study::ObserverStudyParams sp = StudyFrom(o, ObserverFrom(o), gp, ep.sim.dt, false);
  const std::vector<study::PostulateRow> result = study::RunPostulateStudy(ep, sp);
  std::vector<std::vector<std::string>> rows = {{"memory", "postulates", "held", "of", "mean dist [m] (median)",
                                                 "turn reversals/min (median)", "ticks on postulated (median)",
                                                 "no graph"}};
  json table = json::array();
  const auto med = [](const std::vector<double>& x, int d) { return x.empty() ? std::string("-") : Fixed(Median(x), d); };
  for (const auto& r : result) {
    rows.push_back({r.memory, r.postulates ? "yes" : "no", std::to_string(r.held), std::to_string(o.seeds),
                    med(r.mean_distance, 2), med(r.turn_reversals_per_min, 1), med(r.ticks_on_postulated, 0),
                    std::to_string(r.no_graph)});
    table.push_back(PostulateJson(r, o.seeds));
  }
  json report = {{"kind", "observe_postulates"}, {"course", ep.course.name}, {"first_seed", sp.first_seed},
                 {"seeds", o.seeds}, {"sensor_noise", ep.sim.sensor_noise}, {"situation_length", sp.graph.situation_length},
                 {"log_intensity_decades", sp.graph.log_intensity_decades}, {"rows", table}, {"created_utc", NowUtc()}};
  const std::string path = (std::filesystem::path(o.out) / "postulates.json").string();
  WriteJson(path, report);
  if (o.json_out) {
    std::cout << report.dump(1) << "\n";
    return 0;
  }
  std::cout << "a follower driven by its graph alone on '" << ep.course.name << "' (held: completed, no leader lost), from "
            << "purposeful memories of 100 s, seeds " << sp.first_seed << ".." << sp.first_seed + static_cast<uint64_t>(o.seeds) - 1
            << "; graph of " << sp.graph.situation_length << "-pair situations, I " << Coding(sp.graph) << "\n";
  PrintTable(rows);
  std::cout << "report: " << path << "\n";
  return 0;
}

}  // namespace

void AddObserve(CLI::App& app, RunFn* run) {
  auto o = std::make_shared<ObserveOpts>();
  auto* cmd = app.add_subcommand("observe", "A robot with its cluster-graph observer (§7.1): locate, predict, surprise, "
                                            "progress, escape; or --study detection");
  cmd->add_option("memory", o->memory, "Memory file the observer's graph is built from");
  cmd->add_option("--scenario", o->scenario, "Scenario file (its evaluate { } section; with --study, its formation { })");
  cmd->add_option("--controller", o->controller, "The robot's controller (" + std::string(control::ControllerKinds()) +
                                                     ", network:FILE or qtable:FILE); default classic");
  cmd->add_option("--course", o->course, "Course: a built-in name or a course file");
  cmd->add_option("--seed", o->seed, "Seed (with --study: the first scored seed)");
  cmd->add_option("--noise", o->noise, "Relative sensor noise (s.d.)");
  cmd->add_option("--left-gain", o->left_gain, "Left microphone gain for the whole run");
  cmd->add_option("--set", o->set, "Scenario overrides in text format");
  const learn::ClusterGraphParams graph = observer::DefaultGraphParams();
  cmd->add_option("--situation-length", o->situation_length,
                  "Pairs per situation of the observer's graph (default " + std::to_string(graph.situation_length) + ")");
  cmd->add_option("--log-intensity", o->log_intensity, "Code I on a log scale of this many decades (0: linear; default " +
                                                           TextNumber(graph.log_intensity_decades) + ", --study traps 3)");
  cmd->add_option("--goal-cluster", o->goal_cluster, "The graph's goal: a cluster index (default: the memory's straight, "
                                                     "balanced situation at its mean level)");
  cmd->add_option("--threshold", o->threshold, "Surprise-rate threshold (with --study: given instead of calibrated)");
  cmd->add_option("--surprise-s", o->observer.surprise_s, "Smoothing of the surprise rate [s]");
  cmd->add_option("--stuck-s", o->observer.stuck_s, "No progress this long before an escape [s]");
  cmd->add_flag("--no-escape", o->no_escape, "Report when stuck, never take over");
  cmd->add_flag("--no-postulate", o->no_postulate, "No postulated situations (mirrors, interpolations, extrapolations)");
  cmd->add_option("--study", o->study, "detection: the surprise rule against the goal rule on the changing-environment "
                                       "experiment; traps: classic logic with and without its observer, a leader behind; wall: the same by a wall's echo; postulates: a graph-driven follower "
                                       "from memories with parts missing, with and without postulated situations");
  cmd->add_option("--network", o->network, "With --study: the followers' network (default the chapter-3 follower)");
  cmd->add_option("--seeds", o->seeds, "With --study: scored seeds")->capture_default_str();
  cmd->add_option("--calibration-seeds", o->calibration_seeds, "With --study: seeds both rules are set on")
      ->capture_default_str();
  cmd->add_option("--false-alarms", o->false_alarms, "With --study: alarms each rule may raise over the calibration seeds")
      ->capture_default_str();
  cmd->add_flag("--no-calibrate-goal", o->no_calibrate_goal, "With --study: the goal rule at its scenario's setting");
  cmd->add_option("-o,--out", o->out, "Report folder");
  cmd->add_flag("--json", o->json_out, "Print the summary as JSON");
  cmd->add_flag("--no-plot", o->no_plot, "Skip the PNG plots");
  cmd->callback([o, cmd, run] {
    o->given = GivenOptions(*cmd);
    *run = [o] {
      for (const auto& [flag, v] : {std::pair<const char*, int>{"--seeds", o->seeds}, {"--calibration-seeds", o->calibration_seeds}})
        if (o->given.count(flag) && v < 1) throw std::invalid_argument(std::string(flag) + " " + std::to_string(v) + ": expected >= 1");
      if (o->false_alarms < 0)
        throw std::invalid_argument("--false-alarms " + std::to_string(o->false_alarms) + ": expected >= 0");
      if (o->study.empty()) return RunObserve(*o);
      if (o->study == "traps") return RunTrapStudy(*o);
      if (o->study == "postulates") return RunPostulateStudy(*o);
      if (o->study == "wall") return RunWallStudy(*o);
      if (o->study == "detection") return RunDetectionStudy(*o);
      throw std::invalid_argument("--study " + o->study + ": expected detection, traps, wall or postulates");
    };
  });
}

}  // namespace shoal::cli
