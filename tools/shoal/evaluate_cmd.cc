// shoal evaluate: the two-lap test of §5.6 for one controller or several side
//   by side over many seeds (figs 5.12-5.20), or the front/back ambiguity
//   test (--ambiguity).
// shoal explore: record a recent memory with an explorer (§5.2, figs 5.1-5.3).
// shoal memory inspect|mirror|drop|merge|csv: look at, extend, cut, join and export memory files.
//
// Nothing is written until every run has succeeded, so a bad controller or
// scenario leaves earlier reports and memories as they were.
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "common/base/atomic_file.h"
#include "common/control/make_controller.h"
#include "common/evaluate/ambiguity.h"
#include "common/evaluate/evaluate.h"
#include "common/evaluate/explore.h"
#include "common/evaluate/teach.h"
#include "common/memory/memory_file.h"
#include "common/memory/memory_ops.h"
#include "common/learn/principle_parts.h"
#include "common/learn/qlearning.h"
#include "tools/shoal/commands.h"
#include "tools/shoal/report.h"

namespace shoal::cli {
namespace {

using nlohmann::json;

json Points(const std::vector<sim::Vec2>& v) {
  json x = json::array(), y = json::array();
  for (const auto& p : v) x.push_back(p.x), y.push_back(p.y);
  return {{"x", x}, {"y", y}};
}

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

const char* kMedianKeys[] = {"mean_distance_m",         "max_distance_m",   "mean_abs_course_diff_deg",
                             "turn_reversals_per_min",  "slope_reversals_per_min", "mean_realign_s",
                             "duration_s"};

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

}  // namespace

control::ControllerSpec ParseAnyController(const std::string& text) {
  if (text.rfind("qtable:", 0) != 0) return control::ParseControllerSpec(text);
  const std::string path = text.substr(7);
  std::string body;
  try {
    body = ReadFile(path);
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("controller ") + e.what());
  }
  learn::QLearnParams qp;
  auto table = std::make_shared<const learn::QTable>(learn::ParseQTable(body, path, &qp));
  control::ControllerSpec s;
  s.kind = "qtable";
  s.network_path = path;
  s.custom = [table, qp](const control::BodyLimits& b) {
    return std::make_unique<learn::QPolicyController>(*table, qp.states, qp, b);
  };
  return s;
}

namespace {

std::vector<control::ControllerSpec> Specs(const std::vector<std::string>& names) {
  if (names.empty())
    throw std::runtime_error(std::string("give --controller (or --compare) with one or more of ") +
                             control::ControllerKinds() + " or qtable:FILE");
  std::vector<control::ControllerSpec> out;
  for (const auto& n : names) out.push_back(ParseAnyController(n));
  return out;
}

int RunEvaluate(const EvalOpts& o) {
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
  evaluate::EvaluationParams params = config::ToEvaluationParams(cfg, src);
  const control::ControllerSettings settings = config::ToControllerSettings(cfg.controller(), src.Nested(cfg, "controller"));
  const auto specs = Specs(o.controllers);
  const auto body = control::BodyLimits::From(params.sim);

  std::vector<std::vector<std::string>> rows = {{"controller", "seeds", "completed", "mean dist [m]", "max dist [m]",
                                                 "mean |course diff| [deg]", "turn reversals/min",
                                                 "slope reversals/min", "re-align [s]", "not re-aligned", "lost leader"}};
  json runs = json::array();
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& spec : specs) {
    json per_seed = json::array();
    std::map<std::string, std::vector<double>> col;
    int completed = 0, not_realigned = 0, lost = 0;
    std::vector<double> realign;  // seeds on which some turn re-aligned: a 0 would read "at once"
    json first;
    for (int k = 0; k < cfg.seeds(); ++k) {
      evaluate::EvaluationParams p = params;
      p.seed = cfg.seed() + static_cast<uint64_t>(k);
      p.record = k == 0;
      auto c = control::MakeController(spec, body, p.sim.dt, settings, Rng::Derive(p.seed, 0x6374726cULL, 1));
      const evaluate::EvaluationResult r = evaluate::Evaluate(p, *c);
      json m = Metrics(r);
      m["seed"] = p.seed;
      for (const char* key : kMedianKeys) col[key].push_back(m[key].get<double>());
      completed += r.completed;
      if (static_cast<int>(r.turns.size()) > r.turns_not_realigned) realign.push_back(r.mean_realign);
      not_realigned += r.turns_not_realigned;
      lost += r.lost_events;
      if (k == 0) {
        first = {{"seed", p.seed},
                 {"time_s", r.time},
                 {"distance_m", r.distance},
                 {"course_diff_deg", r.course_diff},
                 {"leader", Points(r.leader_path)},
                 {"follower", Points(r.follower_path)},
                 {"turn_starts_s", json::array()}};
        for (const auto& t : r.turns) first["turn_starts_s"].push_back(t.start);
      }
      per_seed.push_back(m);
    }
    json median;
    for (const auto& [key, v] : col) median[key] = Median(v);
    // Over the seeds on which some turn re-aligned, as the table; null if none did.
    median["mean_realign_s"] = realign.empty() ? json(nullptr) : json(Median(realign));
    median["completed"] = completed;
    median["turns_not_realigned_total"] = not_realigned;
    median["lost_leader_events_total"] = lost;
    runs.push_back({{"controller", spec.label()}, {"kind", spec.kind}, {"network", spec.network_path},
                    {"median", median}, {"per_seed", per_seed}, {"series", first}});
    rows.push_back({spec.label(), std::to_string(cfg.seeds()), std::to_string(completed),
                    Fixed(median["mean_distance_m"], 2), Fixed(median["max_distance_m"], 2),
                    Fixed(median["mean_abs_course_diff_deg"], 2), Fixed(median["turn_reversals_per_min"], 1),
                    Fixed(median["slope_reversals_per_min"], 1), realign.empty() ? std::string("-") : Fixed(Median(realign), 2),
                    std::to_string(not_realigned), std::to_string(lost)});
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  json report = {{"kind", "evaluate"},
                 {"course", params.course.name},
                 {"laps", params.course.laps},
                 {"seeds", cfg.seeds()},
                 {"first_seed", cfg.seed()},
                 {"sensor_noise", params.sim.sensor_noise},
                 {"left_gain", params.sim.left_gain},
                 {"right_gain", params.sim.right_gain},
                 {"sensor_offset_m", params.sim.sensor_offset},
                 {"oscillation_band_deg", params.oscillation_band_deg},
                 {"align_deg", params.align_deg},
                 {"wall_seconds", wall},
                 {"created_utc", NowUtc()},
                 {"runs", runs}};
  const std::string path = (std::filesystem::path(o.out) / "evaluate.json").string();
  WriteJson(path, report);
  if (!o.no_plot) Plot("plot_evaluate.py", path, (std::filesystem::path(o.out) / "evaluate").string());
  if (o.json_out) {
    for (auto& r : report["runs"]) r.erase("series");
    std::cout << report.dump(1) << "\n";
  } else {
    std::cout << "two-lap test on course '" << params.course.name << "', " << cfg.seeds() << " seed(s) from "
              << cfg.seed() << ", sensor noise " << params.sim.sensor_noise << " (medians over seeds; "
              << "reversals counted within " << params.oscillation_band_deg << " deg of zero course difference)\n";
    PrintTable(rows);
    std::cout << "report: " << path << (o.no_plot ? "" : " (+ evaluate_distance.png, evaluate_course.png, evaluate_paths.png)")
              << "; " << Fixed(wall, 2) << " s for " << specs.size() * static_cast<size_t>(cfg.seeds()) << " evaluations\n";
  }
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
  const auto specs = Specs(o.controllers);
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

struct ExploreOpts {
  std::string scenario, out = "reports/explore", source, set;
  std::vector<std::string> explorers = {"purposeful"};
  double seconds = 0;
  int64_t seed = -1;
  int seeds = 1;
  bool csv = false, no_plot = false, json_out = false;
  bool teach = false;
  evaluate::TeachParams teacher;
  std::set<std::string> given;  // GivenOptions
};

// explore --teach: the teacher's sector-labelled samples (§4.2.3).
int RunTeachCmd(const ExploreOpts& o, const evaluate::ExploreParams& explore, uint32_t robot, const std::string& scenario) {
  evaluate::TeachParams p = o.teacher;
  p.sim = explore.sim;
  p.seed = explore.seed;
  const evaluate::TeachResult r = evaluate::Teach(p);
  memory::MemoryFile m;
  m.header = {robot, "teach",
              "teacher: " + std::to_string(p.positions) + " positions x " + std::to_string(p.samples) +
                  " samples per sector, front +/-" + Fixed(p.front_deg, 1) + " deg, " + Fixed(p.min_distance, 2) + "-" +
                  Fixed(p.max_distance, 2) + " m (" + scenario +
                  (o.set.empty() ? std::string() : " with --set '" + o.set + "'") + ")",
              p.seed, p.sim.dt, NowUtc(), "shoal explore --teach"};
  m.pairs = r.pairs;
  const std::filesystem::path dir(o.out);
  const std::string file = (dir / "memory-teach.pb").string();
  memory::SaveMemory(file, m);
  if (o.csv) WriteFileAtomic((dir / "memory-teach.csv").string(), memory::MemoryCsv(m));
  json report = {{"kind", "teach"}, {"memory", file}, {"seed", p.seed}, {"front_deg", p.front_deg},
                 {"positions_per_sector", p.positions}, {"samples_per_position", p.samples},
                 {"samples", {{"left", r.per_sector[0]}, {"front", r.per_sector[1]}, {"right", r.per_sector[2]}}}};
  WriteJson((dir / "teach.json").string(), report);
  if (o.json_out) {
    std::cout << report.dump(1) << "\n";
  } else {
    std::cout << "teacher moved the source to " << p.positions << " places in each sector (left, front +/-"
              << Fixed(p.front_deg, 1) << " deg, right; " << Fixed(p.min_distance, 2) << "-" << Fixed(p.max_distance, 2)
              << " m), " << p.samples << " readings at each: " << r.per_sector[0] << " / " << r.per_sector[1] << " / "
              << r.per_sector[2] << " samples\nmemory: " << file << " (learn from it with shoal learn --algorithm "
              << "onboard-estimation)\n";
  }
  return 0;
}

// memory-purposeful.pb, memory-network-net.pb, ...: one file per explorer.
std::string MemoryFileName(const control::ControllerSpec& spec) {
  std::string name = spec.label();
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '-';
  return "memory-" + name + ".pb";
}

int RunExploreCmd(const ExploreOpts& o) {
  LoadedScenario s = LoadScenario(o.scenario);
  std::string f;
  if (o.given.count("--seconds")) f += " seconds: " + TextNumber(o.seconds);
  CheckSeed(o.given, o.seed);
  if (o.given.count("--seed")) f += " seed: " + std::to_string(o.seed);
  if (!o.source.empty())
    f += std::string(" source: ") + (o.source == "moving" ? "MOVING" : o.source == "passing" ? "PASSING" : "STATIONARY");
  if (!f.empty()) ApplyOverrides("explore {" + f + " }", &s);
  ApplyOverrides(o.set, &s);
  if (o.seeds < 1) throw std::runtime_error("--seeds " + std::to_string(o.seeds) + ": expected >= 1");
  const proto::ExploreConfig& cfg = s.msg.explore();
  const config::Source src = s.source->Nested(s.msg, "explore");
  const evaluate::ExploreParams params = config::ToExploreParams(cfg, src);
  const control::ControllerSettings settings = config::ToControllerSettings(cfg.controller(), src.Nested(cfg, "controller"));
  if (o.teach) return RunTeachCmd(o, params, cfg.robot(), s.source->path());
  const auto specs = Specs(o.explorers);
  const auto body = control::BodyLimits::From(params.sim);
  for (size_t i = 0; i < specs.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (MemoryFileName(specs[i]) == MemoryFileName(specs[j]))
        throw std::runtime_error("--explorer " + o.explorers[i] + " is given twice (both would write " +
                                 MemoryFileName(specs[i]) + ")");

  std::vector<std::vector<std::string>> rows = {{"explorer", "seeds", "in zone (median)", "usable L/R diff", "mean dist [m]",
                                                 "left / straight / right", "rising / dropping", "memory"}};
  json runs = json::array();
  std::vector<std::pair<std::string, memory::MemoryFile>> files;
  for (const auto& spec : specs) {
    std::vector<double> zone, usable, dist;
    json first;
    memory::MemoryStats st0;
    for (int k = 0; k < o.seeds; ++k) {
      evaluate::ExploreParams p = params;
      p.seed = params.seed + static_cast<uint64_t>(k);
      auto c = control::MakeController(spec, body, p.sim.dt, settings, Rng::Derive(p.seed, 0x6578706cULL, 1));
      evaluate::ExploreResult r = evaluate::Explore(p, *c);
      const memory::MemoryStats st = memory::Summarise(r.pairs);
      zone.push_back(r.in_zone_fraction);
      usable.push_back(st.usable_fraction);
      dist.push_back(r.mean_distance);
      if (k == 0) {
        st0 = st;
        memory::MemoryFile m;
        m.header = {cfg.robot(), spec.label(), std::string("explore ") + evaluate::SourceMotionName(p.source) +
                                                   " source (" + s.source->path() +
                                                   (o.set.empty() ? std::string() : " with --set '" + o.set + "'") + ")",
                    p.seed, p.sim.dt, NowUtc(), "shoal explore"};
        m.pairs = std::move(r.pairs);
        // Every 5th tick is plenty for a plot of the path.
        std::vector<sim::Vec2> robot, source;
        json intensity = json::array(), part = json::array();
        const auto parts = learn::PartPerPair(m.pairs, {});
        for (size_t i = 0; i < m.pairs.size(); i += 5) {
          robot.push_back({m.pairs[i].x, m.pairs[i].y});
          source.push_back(r.source_path[i]);
          intensity.push_back(m.pairs[i].intensity);
          part.push_back(static_cast<int>(parts[i]));
        }
        first = {{"seed", p.seed}, {"robot", Points(robot)}, {"source", Points(source)}, {"intensity", intensity},
                 {"part", part}};
        files.emplace_back(spec.label(), std::move(m));
      }
    }
    const std::string file = MemoryFileName(spec);
    runs.push_back({{"explorer", spec.label()},
                    {"memory", file},
                    {"in_zone_median", Median(zone)},
                    {"in_zone", zone},
                    {"usable_difference_median", Median(usable)},
                    {"mean_distance_median_m", Median(dist)},
                    {"actions_first_seed", {st0.actions[0], st0.actions[1], st0.actions[2]}},
                    {"rising_first_seed", st0.rising},
                    {"dropping_first_seed", st0.dropping},
                    {"first", first}});
    rows.push_back({spec.label(), std::to_string(o.seeds), Fixed(100 * Median(zone), 1) + " %",
                    Fixed(100 * Median(usable), 1) + " %", Fixed(Median(dist), 2),
                    std::to_string(st0.actions[0]) + " / " + std::to_string(st0.actions[1]) + " / " +
                        std::to_string(st0.actions[2]),
                    std::to_string(st0.rising) + " / " + std::to_string(st0.dropping), file});
  }
  // Everything ran: now write.
  const std::filesystem::path dir(o.out);
  for (size_t i = 0; i < files.size(); ++i) {
    const std::string file = runs[i]["memory"];
    memory::SaveMemory((dir / file).string(), files[i].second);
    if (o.csv) WriteFileAtomic((dir / (file.substr(0, file.size() - 3) + ".csv")).string(), memory::MemoryCsv(files[i].second));
  }
  json report = {{"kind", "explore"},
                 {"seconds", params.seconds},
                 {"source", evaluate::SourceMotionName(params.source)},
                 {"info_radius_m", params.info_radius},
                 {"start_distance_m", params.start_distance},
                 {"first_seed", params.seed},
                 {"seeds", o.seeds},
                 {"created_utc", NowUtc()},
                 {"runs", runs}};
  const std::string path = (dir / "explore.json").string();
  WriteJson(path, report);
  if (!o.no_plot) {
    // The paths come from the memories themselves (their ground-truth poses).
    Plot("plot_explore.py", path, (dir / "explore").string());
  }
  if (o.json_out) {
    for (auto& r : report["runs"]) r.erase("first");
    std::cout << report.dump(1) << "\n";
  } else {
    std::cout << params.seconds << " s around a " << evaluate::SourceMotionName(params.source)
              << " source; \"in zone\" = within " << params.info_radius << " m of it (fig 5.1)\n";
    PrintTable(rows);
    std::cout << "memories and report in " << o.out << "/ (explore.json" << (o.no_plot ? "" : ", explore_paths.png")
              << ")\n";
  }
  return 0;
}

// The memory's CSV with each pair's principle part (0 rising, 1 stable,
// 2 dropping, 3 fluctuating) as principle parts cuts it, for fig 5.8's
// colours: the plot shows what the learner saw.
std::string CsvWithParts(const memory::MemoryFile& m) {
  const std::string csv = memory::MemoryCsv(m);
  const auto parts = learn::PartPerPair(m.pairs, {});
  std::string out;
  size_t row = 0, pos = 0;
  while (pos < csv.size()) {
    const size_t end = csv.find('\n', pos);
    out += csv.substr(pos, end - pos);
    out += row == 0 ? ",part" : "," + std::to_string(static_cast<int>(parts[row - 1]));
    out += '\n';
    ++row;
    pos = end + 1;
  }
  return out;
}

void PrintStats(const memory::MemoryFile& m, const std::string& path) {
  const memory::MemoryStats st = memory::Summarise(m.pairs);
  const auto& h = m.header;
  std::cout << path << ": " << st.pairs << " sensor/action pairs over " << Fixed(st.seconds, 2) << " s (dt "
            << h.dt << " s)\n"
            << "  robot " << h.robot << ", recorded by " << (h.recorder.empty() ? "?" : h.recorder) << " under '"
            << h.controller << "', " << h.scenario << ", seed " << h.seed << ", " << h.created_utc << "\n";
  auto pct = [&](size_t k) { return st.pairs ? Fixed(100.0 * static_cast<double>(k) / static_cast<double>(st.pairs), 1) : "0"; };
  std::cout << "  actions: left " << st.actions[0] << " (" << pct(st.actions[0]) << " %), straight " << st.actions[1]
            << " (" << pct(st.actions[1]) << " %), right " << st.actions[2] << " (" << pct(st.actions[2]) << " %)\n"
            << "  intensity: min " << st.intensity_min << ", mean " << st.intensity_mean << ", max "
            << st.intensity_max << "\n"
            << "  goal trend step to step: rising " << st.rising << ", dropping " << st.dropping << ", unchanged "
            << st.stable << "\n"
            << "  usable left/right difference (>= 5 %): " << Fixed(100 * st.usable_fraction, 1)
            << " % of pairs\n"
            << "  ground-truth poses: " << (st.with_pose == st.pairs && st.pairs ? "yes (simulator)" : "no") << "\n";
}

}  // namespace

void AddEvaluate(CLI::App& app, RunFn* run) {
  auto* cmd = app.add_subcommand("evaluate", "The two-lap test of §5.6 for one or several controllers (figs 5.12-5.20)");
  auto o = std::make_shared<EvalOpts>();
  cmd->add_option("--scenario", o->scenario, "Scenario file (its evaluate { } / ambiguity { } sections); default built in");
  cmd->add_option("--controller,--compare", o->controllers,
                  std::string("Controllers to judge side by side: ") + control::ControllerKinds())
      ->expected(1, -1);
  cmd->add_option("--course", o->course, "Course: a built-in name (two_lap) or a course file");
  cmd->add_option("--seeds", o->seeds, "Seeds per controller (default 10)");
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

void AddExplore(CLI::App& app, RunFn* run) {
  auto* cmd = app.add_subcommand("explore", "Record a recent memory with an explorer around a sound source (§5.2)");
  auto o = std::make_shared<ExploreOpts>();
  cmd->add_option("--scenario", o->scenario, "Scenario file (its explore { } section); default built in");
  cmd->add_option("--explorer", o->explorers, std::string("One or several of ") + control::ControllerKinds())
      ->expected(1, -1);
  cmd->add_option("--seconds", o->seconds, "Length of the drive, at most 3600 (default 100)");
  cmd->add_option("--source", o->source, "stationary, moving, or passing (drives past a robot that may only turn)")
      ->check(CLI::IsMember({"stationary", "moving", "passing"}));
  cmd->add_option("--seed", o->seed, "Seed (start bearing and heading, random choices, noise)");
  cmd->add_option("--seeds", o->seeds, "Seeds per explorer for the table's medians (the memory is the first seed's)");
  cmd->add_option("--set", o->set, "Scenario overrides in text format, e.g. 'explore { info_radius_m: 4 }'");
  cmd->add_flag("--csv", o->csv, "Also write each memory as CSV");
  cmd->add_option("-o,--out", o->out, "Folder for the memories and the report");
  cmd->add_flag("--json", o->json_out, "Print the summary as JSON");
  cmd->add_flag("--no-plot", o->no_plot, "Skip the PNG plot");
  cmd->add_flag("--teach", o->teach, "Record a teacher's sector-labelled samples instead (§4.2.3, onboard estimation)");
  cmd->add_option("--positions", o->teacher.positions, "teach: source positions per sector (default 40)");
  cmd->add_option("--samples", o->teacher.samples, "teach: readings at each position (default 5)");
  cmd->add_option("--front-deg", o->teacher.front_deg, "teach: half-width of the front sector (default 15)");
  cmd->add_option("--min-distance", o->teacher.min_distance, "teach: nearest the source is put [m] (default 0.5)");
  cmd->add_option("--max-distance", o->teacher.max_distance, "teach: farthest the source is put [m] (default 5)");
  cmd->callback([o, run, cmd] {
    o->given = GivenOptions(*cmd);
    *run = [o] { return RunExploreCmd(*o); };
  });
}

void AddMemory(CLI::App& app, RunFn* run) {
  auto* cmd = app.add_subcommand("memory", "Recent-memory files: inspect, mirror, drop, merge, csv");
  cmd->require_subcommand(1);
  struct Opts {
    std::string in, out, plot, action;
    std::vector<std::string> ins;
  };
  auto o = std::make_shared<Opts>();
  auto* inspect = cmd->add_subcommand("inspect", "Print a memory's header and statistics; plot its path (figs 5.2, 5.3, 5.8)");
  inspect->add_option("file", o->in, "Memory file")->required();
  inspect->add_option("--plot", o->plot, "Write PREFIX_path.png and PREFIX_intensity.png");
  inspect->callback([o, run] {
    *run = [o] {
      const memory::MemoryFile m = memory::LoadMemory(o->in);
      PrintStats(m, o->in);
      if (!o->plot.empty()) {
        const std::string csv = o->plot + "_memory.csv";
        WriteFileAtomic(csv, CsvWithParts(m));
        if (Plot("plot_memory.py", csv, o->plot)) std::cout << "plots: " << o->plot << "_path.png, " << o->plot << "_intensity.png\n";
        std::filesystem::remove(csv);
      }
      return 0;
    };
  });
  auto* mirror = cmd->add_subcommand("mirror", "Append each pair's mirror image (§5.4): ears swapped, left <-> right");
  mirror->add_option("file", o->in, "Memory file")->required();
  mirror->add_option("-o,--out", o->out, "Output memory file")->required();
  mirror->callback([o, run] {
    *run = [o] {
      memory::MemoryFile m = memory::LoadMemory(o->in);
      m.pairs = memory::WithMirrors(m.pairs);
      m.header.recorder += " + mirrored";
      memory::SaveMemory(o->out, m);
      PrintStats(m, o->out);
      return 0;
    };
  });
  auto* drop = cmd->add_subcommand("drop", "Remove every pair of one action (a memory lacking, say, right turns)");
  drop->add_option("file", o->in, "Memory file")->required();
  drop->add_option("--action", o->action, "left, straight or right")->required()->check(CLI::IsMember({"left", "straight", "right"}));
  drop->add_option("-o,--out", o->out, "Output memory file")->required();
  drop->callback([o, run] {
    *run = [o] {
      memory::MemoryFile m = memory::LoadMemory(o->in);
      const int8_t a = o->action == "left" ? -1 : o->action == "right" ? 1 : 0;
      m.pairs = memory::WithoutAction(m.pairs, a);
      if (m.pairs.empty()) throw std::runtime_error(o->in + ": every pair is " + o->action + "; nothing would be left");
      m.header.recorder += " - " + o->action;
      memory::SaveMemory(o->out, m);
      PrintStats(m, o->out);
      return 0;
    };
  });
  auto* merge = cmd->add_subcommand("merge", "Join memories into one (later ones after a tick gap, so no learner joins across)");
  merge->add_option("files", o->ins, "Memory files, in order")->required()->expected(2, -1);
  merge->add_option("-o,--out", o->out, "Output memory file")->required();
  merge->callback([o, run] {
    *run = [o] {
      memory::MemoryFile m = memory::LoadMemory(o->ins[0]);
      for (size_t i = 1; i < o->ins.size(); ++i) {
        const memory::MemoryFile next = memory::LoadMemory(o->ins[i]);
        if (next.header.dt != m.header.dt)
          throw std::runtime_error(o->ins[i] + ": dt " + std::to_string(next.header.dt) + " s differs from " +
                                   o->ins[0] + "'s " + std::to_string(m.header.dt) + " s");
        const uint64_t tick0 = m.pairs.empty() ? 0 : m.pairs.back().tick + 2;
        const double time0 = m.pairs.empty() ? 0 : m.pairs.back().time + 2 * m.header.dt;
        const uint64_t first = next.pairs.empty() ? 0 : next.pairs.front().tick;
        const double first_t = next.pairs.empty() ? 0 : next.pairs.front().time;
        for (auto p : next.pairs) {
          p.tick = p.tick - first + tick0;
          p.time = p.time - first_t + time0;
          m.pairs.push_back(p);
        }
        m.header.controller += " + " + next.header.controller;
        m.header.scenario += " + " + next.header.scenario;
      }
      m.header.recorder += " (merged)";
      memory::SaveMemory(o->out, m);
      PrintStats(m, o->out);
      return 0;
    };
  });
  auto* csv = cmd->add_subcommand("csv", "Write a memory as CSV (one row per pair)");
  csv->add_option("file", o->in, "Memory file")->required();
  csv->add_option("-o,--out", o->out, "CSV file (default: standard output)");
  csv->callback([o, run] {
    *run = [o] {
      const memory::MemoryFile m = memory::LoadMemory(o->in);
      if (o->out.empty()) std::cout << memory::MemoryCsv(m);
      else WriteFileAtomic(o->out, memory::MemoryCsv(m));
      return 0;
    };
  });
}

}  // namespace shoal::cli
