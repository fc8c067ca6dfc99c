// shoal formation: N robots in a line or tree for T simulated minutes under a
// network or the classic-logic baseline (§3.5, figs 3.9-3.15); shoal demo.
#include <cmath>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "common/base/atomic_file.h"
#include "common/control/classic_logic.h"
#include "common/control/make_controller.h"
#include "common/control/network_controller.h"
#include "common/nn/network_file.h"
#include "tools/shoal/commands.h"
#include "tools/shoal/launch.h"
#include "tools/shoal/report.h"

namespace shoal::cli {
namespace {

struct RunSpec {
  std::string controller;  // a controller kind (control/make_controller.h)
  std::shared_ptr<const nn::Network> network;
  std::string network_path;
};

struct RunOutcome {
  RunSpec spec;
  formation::FormationResult result;
  double wall = 0;
};

// `trace_path`: write every tick's poses there (one controller only).
std::vector<RunOutcome> RunFormations(const proto::FormationConfig& cfg, const config::Source& src,
                                      const std::vector<RunSpec>& specs, const std::string& trace_path = "") {
  const formation::FormationParams params = config::ToFormationParams(cfg, src);
  control::ControllerSettings settings = config::ToControllerSettings(cfg.controller(), src.Nested(cfg, "controller"));
  if (cfg.has_classic()) settings.classic = config::ToClassicLogic(cfg.classic(), src.Nested(cfg, "classic"));
  const sim::LeaderPlan plan = config::ToLeaderPlan(cfg, src);
  std::vector<RunOutcome> out;
  for (const auto& spec : specs) {
    std::unique_ptr<sim::LeaderPilot> pilot = plan.MakePilot();
    const auto body = control::BodyLimits::From(params.sim);
    const control::ControllerSpec cs{spec.controller, spec.network_path, spec.network, {}};
    formation::ControllerFactory factory = [&](int robot) -> std::unique_ptr<control::Controller> {
      return control::MakeController(cs, body, params.sim.dt, settings, Rng::Derive(params.seed, 0x6374726cULL, robot));
    };
    const auto t0 = std::chrono::steady_clock::now();
    std::string trace;
    formation::StepHook hook;
    if (!trace_path.empty()) hook = [&](const sim::World& w) { formation::AppendTrace(w, &trace); };
    RunOutcome r{spec, formation::RunFormation(params, *pilot, plan.start_heading, plan.start, factory, hook), 0};
    if (!trace_path.empty()) WriteFileAtomic(trace_path, trace);
    r.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out.push_back(std::move(r));
  }
  return out;
}

std::shared_ptr<const nn::Network> LoadFollower(const std::string& path) {
  nn::NetworkRecord rec = nn::LoadNetwork(path);
  auto net = std::make_shared<const nn::Network>(std::move(rec.network));
  try {
    // Construct once to check the network fits the follower's two ears and outputs.
    control::NetworkController check(net, {});
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  return net;
}

std::vector<RunSpec> ParseControllers(const std::string& list, const std::string& network_path,
                                      std::shared_ptr<const nn::Network> network) {
  std::vector<RunSpec> specs;
  std::stringstream ss(list);
  std::string name;
  while (std::getline(ss, name, ',')) {
    if (name == "classic" || name == "behavior" || name == "random" || name == "pattern" || name == "purposeful") {
      specs.push_back({name, nullptr, ""});
    } else if (name.rfind("network:", 0) == 0) {
      const control::ControllerSpec cs = control::ParseControllerSpec(name);
      specs.push_back({"network", cs.network, cs.network_path});
    } else if (name == "network") {
      if (!network) {
        if (network_path.empty()) throw std::runtime_error("--controller network needs --network FILE");
        network = LoadFollower(network_path);
      }
      specs.push_back({"network", network, network_path});
    } else {
      throw std::runtime_error("--controller " + name + ": expected network (with --network FILE) or " +
                               control::ControllerKinds() + ", comma-separated");
    }
  }
  if (specs.empty()) throw std::runtime_error(std::string("--controller: expected at least one of network, ") + control::ControllerKinds());
  return specs;
}

// Where the lost followers' leaders were when the followers last had them
// near (formation::LossEvent), against how often a near leader is behind.
void PrintLosses(const std::string& controller, const formation::FormationResult& r) {
  if (r.losses.empty()) return;
  int behind = 0;
  std::vector<double> turned, closest;
  for (const auto& e : r.losses) {
    if (e.near_at_s < 0) continue;
    behind += e.behind;
    turned.push_back(e.leader_turned_deg);
    closest.push_back(e.closest_m);
  }
  const double base = r.near_samples ? 100.0 * static_cast<double>(r.near_samples_behind) / static_cast<double>(r.near_samples) : 0;
  std::cout << controller << ": of " << r.losses.size() << " lost-leader event(s), " << turned.size()
            << " came after the follower had its leader near; then the leader was behind the follower's ears in "
            << behind << " (near leaders are behind on " << Fixed(base, 1) << " % of the 0.2 s samples)";
  if (!turned.empty())
    std::cout << ", it had turned a median " << Fixed(Median(turned), 0) << " deg in the 5 s before, and the two had come within a median "
              << Fixed(Median(closest), 2) << " m";
  std::cout << "\n";
}

// Writes formation.json (+ PNGs) and prints the side-by-side table.
std::string Report(const proto::FormationConfig& cfg, const std::vector<RunOutcome>& runs, const std::string& out_dir,
                   bool plot, bool json_out, double dt) {
  using nlohmann::json;
  json jr = json::array();
  for (const auto& r : runs) {
    json j = FormationToJson(r.result, true);
    j["controller"] = r.spec.controller;
    if (!r.spec.network_path.empty()) j["network"] = r.spec.network_path;
    j["wall_seconds"] = r.wall;
    j["simulated_seconds"] = static_cast<double>(r.result.steps) * dt;
    jr.push_back(j);
  }
  const bool tree = cfg.kind() == proto::TREE;
  json report = {{"kind", "formation"},
                 {"formation", tree ? "tree" : "line"},
                 {"robots", cfg.robots()},
                 {"minutes", cfg.minutes()},
                 {"leader", cfg.leader_case() == proto::FormationConfig::kCourse ? "course " + cfg.course() : "random autopilot"},
                 {"lost_leader_distance_m", cfg.lost_leader_distance_m()},
                 {"settle_s", cfg.settle_s()},
                 {"collisions", !cfg.sim().has_collisions() || cfg.sim().collisions()},
                 {"sensors", cfg.has_acoustics() ? "acoustic rendering" : "analytic"},
                 {"seed", cfg.seed()},
                 {"runs", jr}};
  const std::string path = (std::filesystem::path(out_dir) / "formation.json").string();
  WriteJson(path, report);
  if (plot) Plot("plot_formation.py", path, (std::filesystem::path(out_dir) / "formation").string());
  if (json_out) {
    json summary = report;
    for (auto& r : summary["runs"]) {
      r.erase("time");
      r.erase("distance");
      r.erase("trajectory");
    }
    summary["report"] = path;
    std::cout << summary.dump(1) << "\n";
    return path;
  }
  std::vector<std::vector<std::string>> rows = {{"controller", "mean d [m]", "max d [m]", "worst pair mean [m]",
                                                 "lost-leader events", "collisions (settled)", "sim time [s]", "wall [s]"}};
  if (tree) rows[0].push_back("min sibling sep [m]");
  for (const auto& r : runs) {
    double worst = 0;
    for (const auto& p : r.result.pairs) worst = std::max(worst, p.mean);
    rows.push_back({r.spec.controller, Fixed(r.result.mean_distance, 2), Fixed(r.result.max_distance, 2), Fixed(worst, 2),
                    std::to_string(r.result.lost_leader_events),
                    std::to_string(r.result.collisions) + " (" + std::to_string(r.result.collisions_settled) + ")",
                    Fixed(static_cast<double>(r.result.steps) * dt, 0), Fixed(r.wall, 2)});
    if (tree) rows.back().push_back(Fixed(r.result.sibling_min_separation, 2));
  }
  std::cout << (tree ? "tree" : "line") << " of " << cfg.robots() << " robots, " << cfg.minutes() << " min, leader: "
            << report["leader"].get<std::string>() << ", " << report["sensors"].get<std::string>() << " sensors (statistics after the first " << cfg.settle_s() << " s)\n";
  PrintTable(rows);
  for (const auto& r : runs) PrintLosses(r.spec.controller, r.result);
  std::cout << "report: " << path << " (+ formation_distance.png, formation_paths.png)\n";
  return path;
}

}  // namespace

namespace {

struct FormationOpts {
  std::string config, out = "reports/formation", kind, course, controller = "network", network;
  int robots = 0;
  double minutes = 0, jitter = -1;
  int64_t seed = -1;
  bool random_leader = false, json = false, no_plot = false, analytic = false;
  std::string collisions, trace;
  std::set<std::string> given;  // GivenOptions
};

// The flags as overrides of the scenario's formation { }, checked as the file's own fields are.
int RunFormationCmd(const FormationOpts& o) {
  LoadedScenario s = LoadScenario(o.config);
  std::string f;
  if (!o.kind.empty()) f += std::string(" kind: ") + (o.kind == "tree" ? "TREE" : "LINE");
  if (o.given.count("--robots")) f += " robots: " + std::to_string(o.robots);
  if (o.given.count("--minutes")) f += " minutes: " + TextNumber(o.minutes);
  CheckSeed(o.given, o.seed);
  if (o.given.count("--seed")) f += " seed: " + std::to_string(o.seed);
  if (o.given.count("--start-heading-jitter")) f += " start_heading_jitter_deg: " + TextNumber(o.jitter);
  if (!o.course.empty()) {
    // A course file named on the command line is relative to the working folder.
    const bool is_path = !config::IsCourseName(o.course);
    f += " course: \"" + (is_path ? std::filesystem::absolute(o.course).string() : o.course) + "\"";
  }
  if (o.random_leader) f += " random_leader { }";
  if (!o.collisions.empty()) f += std::string(" sim { collisions: ") + (o.collisions == "on" ? "true" : "false") + " }";
  if (!f.empty()) ApplyOverrides("formation {" + f + " }", &s);
  if (o.analytic) s.msg.mutable_formation()->clear_acoustics();
  const config::Source src = s.source->Nested(s.msg, "formation");
  const auto specs = ParseControllers(o.controller, o.network, nullptr);
  if (!o.trace.empty() && specs.size() != 1) throw std::runtime_error("--trace: give one --controller");
  const auto runs = RunFormations(s.msg.formation(), src, specs, o.trace);
  Report(s.msg.formation(), runs, o.out, !o.no_plot, o.json, s.msg.formation().sim().dt_s());
  return 0;
}

}  // namespace

void AddFormation(CLI::App& app, RunFn* run) {
  auto* cmd = app.add_subcommand("formation", "Run a line or tree formation of N robots (figs 3.9-3.15)");
  auto o = std::make_shared<FormationOpts>();
  cmd->add_option("--config", o->config, "Scenario file (its formation { } section); default: the built-in demo scenario");
  cmd->add_option("--kind", o->kind, "line or tree")->check(CLI::IsMember({"line", "tree"}));
  cmd->add_option("--robots", o->robots, "Robots including the leader");
  cmd->add_option("--minutes", o->minutes, "Simulated minutes");
  cmd->add_option("--course", o->course, "Leader course: a built-in name (two_lap) or a course file");
  cmd->add_flag("--random-leader", o->random_leader, "Leader on the random autopilot instead of a course");
  cmd->add_flag("--analytic", o->analytic,
                "Hear with the analytic sensor model even if the scenario renders sound (its acoustics { }), "
                "to run the same formation both ways");
  cmd->add_option("--controller", o->controller, "network (--network FILE), classic, behavior, random, pattern, purposeful or network:FILE; several comma-separated run side by side");
  cmd->add_option("--network", o->network, "Follower network (.pb, .txtpb or the dissertation's text format)");
  cmd->add_option("--collisions", o->collisions, "on or off (default: the scenario's sim { collisions }, on when it says nothing)")->check(CLI::IsMember({"on", "off"}));
  cmd->add_option("--seed", o->seed, "Seed of the start headings and the random autopilot");
  cmd->add_option("--start-heading-jitter", o->jitter,
                  "Followers start facing the leader's heading +/- this many degrees (default " +
                      TextNumber(proto::FormationConfig::default_instance().start_heading_jitter_deg()) +
                      ": random, as the dissertation)");
  cmd->add_option("--trace", o->trace,
                  "Write every robot's pose after every tick to this file (one controller only); "
                  "a lockstep distributed run writes the same file");
  cmd->add_option("-o,--out", o->out, "Report folder");
  cmd->add_flag("--json", o->json, "Print the summary as JSON");
  cmd->add_flag("--no-plot", o->no_plot, "Skip the PNG plots");
  cmd->callback([o, run, cmd] {
    o->given = GivenOptions(*cmd);
    *run = [o] { return RunFormationCmd(*o); };
  });
}

namespace {

struct DemoOpts {
  std::string out = "reports/demo", config, dds;
  bool no_plot = false;
  int threads = -1;
};

// The distributed run's verdict: it ran, and in lockstep it reproduced the
// in-process run; the grown network never lost its leader. 0 or 1.
int JudgeDistributed(const LaunchResult& dist, const formation::FormationResult& in_process, bool lockstep,
                     const std::string& out) {
  if (dist.exit_code != 0 || !dist.world.is_object()) {
    std::cout << "demo: the distributed run failed: " << dist.error << "; exit status 1\n";
    return 1;
  }
  int status = 0;
  const double dmean = dist.world["mean_distance_m"].get<double>();
  const int lost = dist.world["lost_leader_events"].get<int>();
  if (lockstep) {
    const bool same = dmean == in_process.mean_distance && lost == in_process.lost_leader_events;
    std::cout << "distributed lockstep run " << (same ? "reproduces" : "DIFFERS FROM") << " the in-process run (mean "
              << Fixed(dmean, 6) << " vs " << Fixed(in_process.mean_distance, 6) << " m)\n";
    if (!same) status = 1;
  }
  std::cout << "reports in " << out << "/: train.json train.png network.pb formation.json formation_*.png "
            << "distributed/{world.json,scenario.txtpb,*.log}\n";
  if (lost != 0) {
    std::cout << "demo: the grown network lost its leader " << lost << " time(s) in the distributed run; exit status 1\n";
    status = 1;
  }
  return status;
}

int RunDemo(const DemoOpts& o) {
  LoadedScenario s = LoadScenario(o.config);
  const std::string name = s.msg.name().empty() ? "scenario" : s.msg.name();
  std::cout << "shoal demo: scenario '" << name << "' (" << s.source->path() << ")\n"
            << "1/3 growing a follower network with the elite GA (population " << s.msg.train().ga().population()
            << ", " << s.msg.train().ga().generations() << " generations)...\n";
  const config::Source fsrc = s.source->Nested(s.msg, "formation");
  TrainOutcome t = RunTrainSessions(s.msg.train(), s.source->Nested(s.msg, "train"), o.out, "", o.threads, !o.no_plot,
                                    false, s.msg.has_formation() ? &s.msg.formation() : nullptr, &fsrc);
  std::cout << "    done in " << Fixed(t.wall_seconds, 2) << " s: best follower's " << ValidationText(t)
            << ", behind a randomly driven leader over 50 fresh tests\n";
  const auto& f = s.msg.formation();
  const bool lockstep = s.msg.distributed().clock() == proto::LOCKSTEP;
  std::cout << "2/3 " << (f.kind() == proto::TREE ? "tree" : "line") << " of " << f.robots() << " robots for "
            << f.minutes() << " simulated minutes as separate processes: world, console (autopilot, pushes the "
            << "network) and " << f.robots() - 1 << " robots, " << (lockstep ? "lockstep" : "real time") << "...\n";
  LaunchOptions l;
  l.scenario = o.config;
  l.network = t.network_path;
  l.out_dir = (std::filesystem::path(o.out) / "distributed").string();
  l.dds = o.dds;
  l.quiet = true;
  const LaunchResult dist = Launch(l);
  PrintLaunchSummary(dist);
  std::cout << "3/3 the same formation in one process, grown network vs classic logic...\n";
  auto net = std::make_shared<const nn::Network>(t.network);
  const auto runs = RunFormations(f, fsrc, {{"network", net, t.network_path}, {"classic", nullptr, ""}});
  Report(f, runs, o.out, !o.no_plot, false, f.sim().dt_s());
  return JudgeDistributed(dist, runs[0].result, lockstep, o.out);
}

}  // namespace

void AddDemo(CLI::App& app, RunFn* run) {
  auto* cmd = app.add_subcommand(
      "demo", "The main job on the built-in scenario: grow a follower, then lead a line with it as separate DDS processes");
  auto o = std::make_shared<DemoOpts>();
  cmd->add_option("-o,--out", o->out, "Report folder");
  cmd->add_option("--config", o->config, "Scenario file instead of the built-in one");
  cmd->add_option("--threads", o->threads, "Fitness threads (0 = all cores)");
  cmd->add_option("--dds", o->dds, "fastdds or cyclonedds for the distributed run (default: $SHOAL_DDS, else the build's)");
  cmd->add_flag("--no-plot", o->no_plot, "Skip the PNG plots");
  cmd->callback([o, run] { *run = [o] { return RunDemo(*o); }; });
}

}  // namespace shoal::cli
