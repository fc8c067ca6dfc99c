// shoal explore: record a recent memory with an explorer (§5.2, figs 5.1-5.3),
//   or a teacher's sector-labelled samples (--teach, §4.2.3).
//
// Nothing is written until every run has succeeded.
#include <cctype>
#include <filesystem>
#include <iostream>

#include "common/base/atomic_file.h"
#include "common/control/make_controller.h"
#include "common/evaluate/explore.h"
#include "common/evaluate/teach.h"
#include "common/learn/principle_parts.h"
#include "common/memory/memory_file.h"
#include "common/memory/memory_ops.h"
#include "tools/shoal/commands.h"
#include "tools/shoal/report.h"

namespace shoal::cli {
namespace {

using nlohmann::json;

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

// Every 5th tick of the first seed's drive, for the plot of fig 5.2: the
// paths, the intensity and the principle part of each sample (as the
// learner cuts the memory, so the colours show what it saw).
json PlotSamples(const std::vector<memory::SensorActionPair>& pairs, const std::vector<sim::Vec2>& source_path,
                 uint64_t seed) {
  std::vector<sim::Vec2> robot, source;
  json intensity = json::array(), part = json::array();
  const auto parts = learn::PartPerPair(pairs, {});
  for (size_t i = 0; i < pairs.size(); i += 5) {
    robot.push_back({pairs[i].x, pairs[i].y});
    source.push_back(source_path[i]);
    intensity.push_back(pairs[i].intensity);
    part.push_back(static_cast<int>(parts[i]));
  }
  return {{"seed", seed}, {"robot", Points(robot)}, {"source", Points(source)}, {"intensity", intensity}, {"part", part}};
}

// memory-purposeful.pb, memory-network-net.pb, ...: one file per explorer.
std::string MemoryFileName(const control::ControllerSpec& spec) {
  std::string name = spec.label();
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '-';
  return "memory-" + name + ".pb";
}

// One explorer over the seeds: its JSON run, its table row, and the first
// seed's memory (the one saved).
struct Explored {
  json run;
  std::vector<std::string> row;
  memory::MemoryFile memory;
};

Explored ExploreOne(const ExploreOpts& o, const evaluate::ExploreParams& params, const control::ControllerSettings& settings,
                    const control::ControllerSpec& spec, const std::string& origin, uint32_t robot) {
  const auto body = control::BodyLimits::From(params.sim);
  Explored out;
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
    if (k > 0) continue;
    st0 = st;
    out.memory.header = {robot, spec.label(),
                         std::string("explore ") + evaluate::SourceMotionName(p.source) + " source (" + origin +
                             (o.set.empty() ? std::string() : " with --set '" + o.set + "'") + ")",
                         p.seed, p.sim.dt, NowUtc(), "shoal explore"};
    out.memory.pairs = std::move(r.pairs);
    first = PlotSamples(out.memory.pairs, r.source_path, p.seed);
  }
  const std::string file = MemoryFileName(spec);
  out.run = {{"explorer", spec.label()}, {"memory", file}, {"in_zone_median", Median(zone)}, {"in_zone", zone},
             {"usable_difference_median", Median(usable)}, {"mean_distance_median_m", Median(dist)},
             {"actions_first_seed", {st0.actions[0], st0.actions[1], st0.actions[2]}},
             {"rising_first_seed", st0.rising}, {"dropping_first_seed", st0.dropping}, {"first", first}};
  out.row = {spec.label(), std::to_string(o.seeds), Fixed(100 * Median(zone), 1) + " %", Fixed(100 * Median(usable), 1) + " %",
             Fixed(Median(dist), 2),
             std::to_string(st0.actions[0]) + " / " + std::to_string(st0.actions[1]) + " / " + std::to_string(st0.actions[2]),
             std::to_string(st0.rising) + " / " + std::to_string(st0.dropping), file};
  return out;
}

LoadedScenario ExploreScenario(const ExploreOpts& o) {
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
  return s;
}

int RunExploreCmd(const ExploreOpts& o) {
  const LoadedScenario s = ExploreScenario(o);
  const proto::ExploreConfig& cfg = s.msg.explore();
  const config::Source src = s.source->Nested(s.msg, "explore");
  const evaluate::ExploreParams params = config::ToExploreParams(cfg, src);
  const control::ControllerSettings settings = config::ToControllerSettings(cfg.controller(), src.Nested(cfg, "controller"));
  if (o.teach) return RunTeachCmd(o, params, cfg.robot(), s.source->path());
  const auto specs = ParseControllers(o.explorers);
  for (size_t i = 0; i < specs.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (MemoryFileName(specs[i]) == MemoryFileName(specs[j]))
        throw std::runtime_error("--explorer " + o.explorers[i] + " is given twice (both would write " +
                                 MemoryFileName(specs[i]) + ")");
  std::vector<std::vector<std::string>> rows = {{"explorer", "seeds", "in zone (median)", "usable L/R diff", "mean dist [m]",
                                                 "left / straight / right", "rising / dropping", "memory"}};
  json runs = json::array();
  std::vector<memory::MemoryFile> files;
  for (const auto& spec : specs) {
    Explored e = ExploreOne(o, params, settings, spec, s.source->path(), cfg.robot());
    runs.push_back(std::move(e.run));
    rows.push_back(std::move(e.row));
    files.push_back(std::move(e.memory));
  }
  // Everything ran: now write.
  const std::filesystem::path dir(o.out);
  for (size_t i = 0; i < files.size(); ++i) {
    const std::string file = runs[i]["memory"];
    memory::SaveMemory((dir / file).string(), files[i]);
    if (o.csv) WriteFileAtomic((dir / (file.substr(0, file.size() - 3) + ".csv")).string(), memory::MemoryCsv(files[i]));
  }
  json report = {{"kind", "explore"}, {"seconds", params.seconds}, {"source", evaluate::SourceMotionName(params.source)},
                 {"info_radius_m", params.info_radius}, {"start_distance_m", params.start_distance},
                 {"first_seed", params.seed}, {"seeds", o.seeds}, {"created_utc", NowUtc()}, {"runs", runs}};
  const std::string path = (dir / "explore.json").string();
  WriteJson(path, report);
  // The paths come from the memories themselves (their ground-truth poses).
  if (!o.no_plot) Plot("plot_explore.py", path, (dir / "explore").string());
  if (o.json_out) {
    for (auto& r : report["runs"]) r.erase("first");
    std::cout << report.dump(1) << "\n";
    return 0;
  }
  std::cout << params.seconds << " s around a " << evaluate::SourceMotionName(params.source)
            << " source; \"in zone\" = within " << params.info_radius << " m of it (fig 5.1)\n";
  PrintTable(rows);
  std::cout << "memories and report in " << o.out << "/ (explore.json" << (o.no_plot ? "" : ", explore_paths.png") << ")\n";
  return 0;
}

}  // namespace

void AddExplore(CLI::App& app, RunFn* run) {
  auto* cmd = app.add_subcommand("explore", "Record a recent memory with an explorer around a sound source (§5.2)");
  auto o = std::make_shared<ExploreOpts>();
  cmd->add_option("--scenario", o->scenario, "Scenario file (its explore { } section); default built in");
  cmd->add_option("--explorer", o->explorers, std::string("One or several of ") + control::ControllerKinds())
      ->expected(1, -1);
  cmd->add_option("--seconds", o->seconds, "Length of the drive, at most 3600 (default " + TextNumber(proto::ExploreConfig::default_instance().seconds()) + ")");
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
  cmd->add_option("--positions", o->teacher.positions, "teach: source positions per sector")->capture_default_str();
  cmd->add_option("--samples", o->teacher.samples, "teach: readings at each position")->capture_default_str();
  cmd->add_option("--front-deg", o->teacher.front_deg, "teach: half-width of the front sector")->capture_default_str();
  cmd->add_option("--min-distance", o->teacher.min_distance, "teach: nearest the source is put [m]")->capture_default_str();
  cmd->add_option("--max-distance", o->teacher.max_distance, "teach: farthest the source is put [m]")->capture_default_str();
  cmd->callback([o, run, cmd] {
    o->given = GivenOptions(*cmd);
    *run = [o] { return RunExploreCmd(*o); };
  });
}

}  // namespace shoal::cli
