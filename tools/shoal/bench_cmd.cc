// shoal bench: prints tables a reader compares; never fails on timing.
//  ga   the dissertation's setup (population 50 x 200 generations x 200 steps, ~20 s
//       in 2005) single-threaded and on all cores, and the same GA and
//       fitness written with DEAP (tools/bench/deap_peer.py) run beside it;
//  sim  robot-steps per second of line formations with collisions on;
//  evaluate  two-lap evaluations per second per controller;
//  learn  each memory learner's wall time (training set + GA, one thread) on
//       memories of growing length, and how the codebook and cluster counts
//       drive the sensor-prediction and cluster-graph costs.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <thread>

#include "common/control/classic_logic.h"
#include "common/control/make_controller.h"
#include "common/control/network_controller.h"
#include "common/evaluate/evaluate.h"
#include "common/evaluate/explore.h"
#include "common/control/explorers.h"
#include "common/learn/cluster_graph.h"
#include "common/learn/registry.h"
#include "common/learn/sensor_prediction.h"
#include "common/observer/graph_observer.h"
#include "common/train/vector_lanes.h"
#include "tools/shoal/bench_dds.h"
#include "tools/shoal/bench_farm.h"
#include "tools/shoal/commands.h"
#include "tools/shoal/report.h"

namespace shoal::cli {
namespace {


train::TrainParams SeedSetup(int population, int generations, int steps) {
  train::TrainParams p;
  p.ga.population = population;
  p.ga.generations = generations;
  p.task.min_steps = p.task.max_steps = steps;
  return p;
}

struct PeerResult {
  bool ok = false;
  double wall = 0;
  double final_best = 0;
  std::string why;
};

PeerResult RunDeapPeer(int population, int generations, int steps, uint64_t seed) {
  PeerResult r;
  const std::string script = DataFile("bench/deap_peer.py");
  const std::string cmd = "/usr/bin/python3 '" + script + "' --population " + std::to_string(population) +
                          " --generations " + std::to_string(generations) + " --steps " + std::to_string(steps) +
                          " --seed " + std::to_string(seed) + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) {
    r.why = "cannot start /usr/bin/python3";
    return r;
  }
  std::string output;
  char buf[512];
  while (fgets(buf, sizeof buf, p)) output += buf;
  const int status = pclose(p);
  const auto brace = output.rfind('{');
  if (status != 0 || brace == std::string::npos) {
    r.why = "peer failed: " + output.substr(0, 300);
    return r;
  }
  try {
    const auto j = nlohmann::json::parse(output.substr(brace));
    r.wall = j.at("wall_seconds").get<double>();
    r.final_best = j.at("final_best").get<double>();
    r.ok = true;
  } catch (const std::exception& e) {
    r.why = std::string("peer output not understood: ") + e.what();
  }
  return r;
}

int BenchGa(int repeats, bool peer, int population, int generations, int steps) {
  train::TrainParams p = SeedSetup(population, generations, steps);
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::cout << "GA benchmark: population " << population << " x " << generations << " generations x " << steps
            << " steps (the dissertation's setup took ~20 s in 2005); " << cores << " core(s); median of " << repeats << "\n";
  std::vector<std::vector<std::string>> rows = {{"implementation", "threads", "wall [s] (median)", "follower-steps/s",
                                                 "final best [m]", "vs shoal 1 thread"}};
  const double steps_total = static_cast<double>(population) * generations * steps;
  double single = 0;
  // Rows: the GA's own stepping (vector lanes on this CPU's widest set) on
  // 1 and all threads; then one thread with each narrower vector set, the
  // scalar lanes with inline turns, and libm's sincos as a World turns (the
  // scores of a World bit for bit): what each step of the fast path buys.
  struct Run {
    std::string label;
    int threads;
    train::LaneStepping stepping;
    train::LaneIsa isa;
  };
  const train::LaneIsa best = train::BestLaneIsa();
  const std::string best_name = train::LaneIsaName(best);
  std::vector<Run> runs = {{"shoal, vector lanes, " + best_name, 1, train::LaneStepping::kVector, best}};
  if (cores > 1) runs.push_back({"shoal, vector lanes, " + best_name, cores, train::LaneStepping::kVector, best});
  for (train::LaneIsa isa : {train::LaneIsa::kAvx2, train::LaneIsa::kGeneric})
    if (isa != best && static_cast<int>(isa) < static_cast<int>(best) && train::LaneIsaSupported(isa))
      runs.push_back({std::string("shoal, vector lanes, ") + train::LaneIsaName(isa), 1, train::LaneStepping::kVector, isa});
  runs.push_back({"shoal, scalar lanes, inline sincos", 1, train::LaneStepping::kInlineTurns, best});
  runs.push_back({"shoal, scalar lanes, libm's sincos", 1, train::LaneStepping::kLibmTurns, best});
  for (const Run& run : runs) {
    p.task.stepping = run.stepping;
    p.task.lane_isa = run.isa;
    ThreadPool pool(run.threads);
    std::vector<double> walls;
    double best_score = 0;
    for (int r = 0; r < repeats; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      const auto res = train::GrowController(p, pool);
      walls.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      best_score = res.ga.best_score;
    }
    const double w = Median(walls);
    if (single == 0) single = w;
    rows.push_back({run.label, std::to_string(run.threads), Fixed(w, 4), Fixed(steps_total / w / 1e6, 1) + " M",
                    Fixed(best_score, 3), Fixed(single / w, 2) + "x"});
  }
  double peer_wall = 0;
  if (peer) {
    const PeerResult pr = RunDeapPeer(population, generations, steps, p.ga.seed);
    if (pr.ok) {
      peer_wall = pr.wall;
      rows.push_back({"DEAP peer (Python+NumPy)", "1", Fixed(pr.wall, 3), Fixed(steps_total / pr.wall / 1e6, 3) + " M",
                      Fixed(pr.final_best, 3), Fixed(single / pr.wall, 4) + "x"});
    } else {
      std::cout << "DEAP peer not run: " << pr.why << "\n";
    }
  }
  PrintTable(rows);
  if (peer_wall > 0) {
    std::cout << "shoal single-threaded is " << Fixed(peer_wall / single, 1) << "x faster than the DEAP peer\n";
  }
  return 0;
}

// Evaluations per second of the two-lap test, one thread, per controller: what
// a learner's sweep over many seeds costs.
int BenchEvaluate(int repeats, const std::string& network_path) {
  LoadedScenario s = LoadScenario("");
  const config::Source src = s.source->Nested(s.msg, "evaluate");
  const evaluate::EvaluationParams base = config::ToEvaluationParams(s.msg.evaluate(), src);
  const control::ControllerSettings settings = config::ToControllerSettings(s.msg.evaluate().controller(), src);
  const auto body = control::BodyLimits::From(base.sim);
  std::vector<std::vector<std::string>> rows = {
      {"controller", "evaluations", "median per evaluation [ms]", "evaluations/s", "sim steps/s", "simulated s per evaluation"}};
  for (const std::string& name : std::vector<std::string>{"classic", "behavior", "purposeful", "network:" + network_path}) {
    const control::ControllerSpec spec = control::ParseControllerSpec(name);
    std::vector<double> wall;
    double steps = 0, simulated = 0;
    const int n = std::max(3, repeats * 10);
    for (int k = 0; k < n; ++k) {
      evaluate::EvaluationParams p = base;
      p.seed = base.seed + static_cast<uint64_t>(k);
      p.record = false;
      auto c = control::MakeController(spec, body, p.sim.dt, settings, Rng::Derive(p.seed, 1));
      const auto t0 = std::chrono::steady_clock::now();
      const evaluate::EvaluationResult r = evaluate::Evaluate(p, *c);
      wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      simulated = r.duration;
      steps += r.duration / p.sim.dt;
    }
    const double med = Median(wall);
    rows.push_back({spec.label(), std::to_string(n), Fixed(1e3 * med, 3), Fixed(1.0 / med, 0),
                    Fixed(simulated / base.sim.dt / med, 0), Fixed(simulated, 1)});
  }
  std::cout << "two-lap evaluations, one thread (course '" << base.course.name << "', sensor noise " << base.sim.sensor_noise
            << "; followers that finish the course run about the same number of steps)\n";
  PrintTable(rows);
  return 0;
}

int BenchSim(const std::vector<int>& sizes, double robot_steps_target) {
  std::cout << "Simulator throughput: line formations, classic-logic followers, collisions on, one thread\n";
  std::vector<std::vector<std::string>> rows = {{"robots", "steps", "wall [s]", "robot-steps/s", "ns per robot-step",
                                                 "x real time", "collisions"}};
  double prev_ns = 0;
  for (int n : sizes) {
    formation::FormationParams fp;
    fp.robots = n;
    fp.record = false;
    fp.trace_losses = false;  // the simulator's throughput, not the formation report's diagnostics
    fp.settle_time = 0;
    const int steps = std::max(100, static_cast<int>(robot_steps_target / n));
    fp.duration = steps * fp.sim.dt;
    sim::RandomAutopilotParams rp;
    sim::RandomAutopilot pilot(rp);
    const auto body = control::BodyLimits::From(fp.sim);
    const control::ClassicLogicParams cl;
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = formation::RunFormation(fp, pilot, 0.0, {0, 0}, [&](int) {
      return std::make_unique<control::ClassicLogicController>(cl, body);
    });
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double rs = static_cast<double>(n) * static_cast<double>(r.steps);
    const double ns = wall / rs * 1e9;
    rows.push_back({std::to_string(n), std::to_string(r.steps), Fixed(wall, 3), Fixed(rs / wall / 1e6, 2) + " M",
                    Fixed(ns, 1) + (prev_ns > 0 ? " (" + Fixed(ns / prev_ns, 2) + "x)" : ""),
                    Fixed(static_cast<double>(r.steps) * fp.sim.dt / wall, 1), std::to_string(r.collisions)});
    prev_ns = ns;
  }
  PrintTable(rows);
  std::cout << "(ns per robot-step flat in N = linear cost; the sorted cell sweep keeps the contact search O(N))\n";
  return 0;
}

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// The training set of `learner` from `m` with its default parameters, but
// for the codebook size or RBF threshold under study.
learn::TrainingSet LearnerSet(const std::string& learner, std::span<const memory::SensorActionPair> m,
                              learn::Fitness* fitness, int codebook = 128, double rbf = 0.9, size_t* clusters = nullptr) {
  const learn::Learner& l = learn::FindLearner(learner);
  learn::LearnerParams p;
  p.sensor_prediction.codebook_size = codebook;
  p.cluster_graph.rbf_threshold = rbf;
  *fitness = l.grow.fitness;
  learn::BuiltSet b = learn::BuildSet(l, {m}, p);
  if (clusters && b.graph) *clusters = b.graph->nodes.size();
  return std::move(b.set);
}

void BenchCodebook(const std::vector<memory::SensorActionPair>& m, int repeats);
void BenchRbf(const std::vector<memory::SensorActionPair>& m, int repeats);
void BenchPaths(int repeats);

int BenchLearn(int repeats) {
  ThreadPool one(1);
  learn::GrowParams gp;
  gp.ga.population = 30;
  gp.ga.generations = 200;
  gp.ga.stall_generations = 0;  // the same GA work whatever the set
  std::cout << "Learning wall time, one thread: training set from a purposeful-but-random memory, then the GA "
               "(population 30 x 200 generations, no early stop); medians of "
            << repeats << "; last column: the learner's own GA as shoal learn runs it (its population and early stop)\n";
  std::vector<std::vector<std::string>> rows = {
      {"learner", "pairs", "examples", "set [s]", "GA [s]", "total [s]", "x per 2x pairs", "shoal learn total [s]"}};
  const std::vector<double> seconds = {20, 40, 80, 160};  // 1000 .. 8000 pairs at 50 Hz
  std::vector<std::vector<memory::SensorActionPair>> memories;
  for (double t : seconds) memories.push_back(evaluate::PurposefulMemory(t));
  for (const std::string& learner : learn::LearnerNames(learn::LearnerInput::kMemory)) {
    double prev = 0;
    for (const auto& m : memories) {
      std::vector<double> set_s, ga_s, own_s;
      size_t examples = 0;
      for (int r = 0; r < repeats; ++r) {
        learn::Fitness f;
        auto t0 = Clock::now();
        const learn::TrainingSet set = LearnerSet(learner, m, &f);
        set_s.push_back(Since(t0));
        examples = set.examples.size();
        gp.fitness = f;
        t0 = Clock::now();
        learn::GrowNetwork(set, gp, one);
        ga_s.push_back(Since(t0));
        learn::GrowParams own = learn::FindLearner(learner).grow;
        own.fitness = f;
        t0 = Clock::now();
        learn::GrowNetwork(set, own, one);
        own_s.push_back(Since(t0));
      }
      const double total = Median(set_s) + Median(ga_s);
      rows.push_back({learner, std::to_string(m.size()), std::to_string(examples), Fixed(Median(set_s), 3),
                      Fixed(Median(ga_s), 3), Fixed(total, 3), prev > 0 ? Fixed(total / prev, 2) : "-",
                      Fixed(Median(set_s) + Median(own_s), 3)});
      prev = total;
    }
  }
  PrintTable(rows);
  const auto& m = memories[1];  // 2000 pairs
  BenchCodebook(m, repeats);
  BenchRbf(m, repeats);
  BenchPaths(repeats);
  return 0;
}

void BenchCodebook(const std::vector<memory::SensorActionPair>& m, int repeats) {
  std::cout << "\nsensor prediction on " << m.size() << " pairs: the Kohonen map is O(situations x codebook x epochs), "
            << "the prediction table O(codebook^2)\n";
  std::vector<std::vector<std::string>> sp = {{"codebook", "set [s]", "x per 2x codebook"}};
  double prev = 0;
  for (int c : {32, 64, 128, 256, 512}) {
    std::vector<double> t;
    for (int r = 0; r < repeats; ++r) {
      learn::Fitness f;
      const auto t0 = Clock::now();
      LearnerSet("sensor-prediction", m, &f, c);
      t.push_back(Since(t0));
    }
    sp.push_back({std::to_string(c), Fixed(Median(t), 3), prev > 0 ? Fixed(Median(t) / prev, 2) : "-"});
    prev = Median(t);
  }
  PrintTable(sp);
}

void BenchRbf(const std::vector<memory::SensorActionPair>& m, int repeats) {
  std::cout << "\ncluster graph on " << m.size() << " pairs: the RBF threshold sets the cluster count; Floyd-Warshall is "
            << "cubic in it\n";
  std::vector<std::vector<std::string>> cg = {{"rbf threshold", "clusters", "set [s]"}};
  for (double rbf : {0.5, 0.7, 0.9, 0.95, 0.98}) {
    std::vector<double> t;
    size_t clusters = 0;
    for (int r = 0; r < repeats; ++r) {
      learn::Fitness f;
      const auto t0 = Clock::now();
      try {
        LearnerSet("cluster-graph", m, &f, 128, rbf, &clusters);
      } catch (const std::invalid_argument&) {
      }
      t.push_back(Since(t0));
    }
    cg.push_back({Fixed(rbf, 2), std::to_string(clusters), Fixed(Median(t), 3)});
  }
  PrintTable(cg);
}

void BenchPaths(int repeats) {
  std::cout << "\nFloyd-Warshall alone on a ring graph with chords (n clusters); last column: the breadth-first "
               "search toward one goal that replaces it above floyd_max_clusters (1000)\n";
  std::vector<std::vector<std::string>> fw = {{"clusters", "wall [s]", "x per 2x clusters", "breadth-first [s]"}};
  double prev = 0;
  for (int n : {125, 250, 500, 1000, 2000}) {
    std::vector<std::vector<int>> adj(static_cast<size_t>(n), std::vector<int>(static_cast<size_t>(n), 0));
    for (int i = 0; i < n; ++i) {
      adj[static_cast<size_t>(i)][static_cast<size_t>((i + 1) % n)] = 1;
      adj[static_cast<size_t>(i)][static_cast<size_t>((i * 7 + 3) % n)] = 1;
    }
    std::vector<double> t;
    for (int r = 0; r < std::max(1, n >= 1000 ? 1 : repeats); ++r) {
      const auto t0 = Clock::now();
      learn::FloydWarshall(adj);
      t.push_back(Since(t0));
    }
    std::vector<double> b;
    for (int r = 0; r < repeats; ++r) {
      const auto t0 = Clock::now();
      learn::BreadthFirstToGoal(adj, 0);
      b.push_back(Since(t0));
    }
    fw.push_back({std::to_string(n), Fixed(Median(t), 4), prev > 0 ? Fixed(Median(t) / prev, 2) : "-", Fixed(Median(b), 4)});
    prev = Median(t);
  }
  PrintTable(fw);
}


// The graph observer runs on the robot every tick: its update against the
// clusters it holds. Graphs of about 200 and 2 000 clusters come from one
// purposeful memory clustered ever finer (the RBF threshold found by
// bisection); another memory is replayed through each.
void BenchObserver(int repeats) {
  const auto memory = evaluate::PurposefulMemory(400, 1), other = evaluate::PurposefulMemory(100, 2);
  std::cout << "Graph observer, one thread: build from a purposeful memory of " << memory.size() << " pairs, then "
            << other.size() << " updates replaying another; medians of " << repeats << "\n";
  std::vector<std::vector<std::string>> rows = {{"target clusters", "clusters", "postulated", "rbf threshold", "build [s]",
                                                 "update [us] median", "update [us] p99", "located [%]"}};
  for (int target : {200, 2000}) {
    learn::ClusterGraphParams gp = observer::DefaultGraphParams();
    double lo = 0.5, hi = 0.99999;
    auto clusters = [&](double th) {
      gp.rbf_threshold = th;
      learn::ClusterGraph g;
      learn::ClusterGraphSet(memory, gp, &g);
      return static_cast<int>(g.codebook.size());
    };
    for (int i = 0; i < 30; ++i) {
      const double mid = 0.5 * (lo + hi);
      (clusters(mid) < target ? lo : hi) = mid;
    }
    gp.rbf_threshold = hi;
    std::vector<double> build_s, med_us, p99_us;
    size_t n = 0, post = 0;
    double located = 0;
    for (int r = 0; r < repeats; ++r) {
      auto t0 = Clock::now();
      observer::GraphObserver o = observer::GraphObserver::FromMemory(memory, gp, {}, 0.02);
      build_s.push_back(Since(t0));
      n = o.experienced();
      post = o.postulated();
      std::vector<double> us;
      us.reserve(other.size());
      for (const auto& q : other) {
        t0 = Clock::now();
        o.Update(q);
        us.push_back(Since(t0) * 1e6);
      }
      med_us.push_back(Median(us));
      std::sort(us.begin(), us.end());
      p99_us.push_back(us[us.size() * 99 / 100]);
      located = 100.0 * static_cast<double>(o.counts().ticks - o.counts().unknown) / static_cast<double>(o.counts().ticks);
    }
    rows.push_back({std::to_string(target), std::to_string(n), std::to_string(post), Fixed(gp.rbf_threshold, 5),
                    Fixed(Median(build_s), 3), Fixed(Median(med_us), 2), Fixed(Median(p99_us), 2), Fixed(located, 1)});
  }
  PrintTable(rows);
}

struct BenchOpts {
  std::string what = "all";
  int repeats = 3, population = 50, generations = 200, steps = 200;
  bool no_peer = false;
  std::vector<int> robots = {10, 100, 1000, 10000};
  double robot_steps = 2e7;
  BenchDdsOptions dds;
  BenchFarmOptions farm;
  BenchSecurityOptions security;
  BenchRecordOptions record;
  BenchDiscoveryOptions discovery;
  DiscoveryPeerOptions peer;
};

void AddDiscoveryOptions(CLI::App* cmd, BenchDiscoveryOptions* discovery, DiscoveryPeerOptions* peer) {
  cmd->add_option("--discovery-participants", discovery->participants, "discovery: participant counts")
      ->capture_default_str()
      ->check(CLI::Range(2, 1000))
      ->delimiter(',');
  cmd->add_option("--discovery-dds", discovery->dds,
                  "discovery: the DDS implementations (fastdds-server: Fast DDS through a discovery server)")
      ->capture_default_str()
      ->check(CLI::IsMember({"fastdds", "fastdds-server", "cyclonedds"}))
      ->delimiter(',');
  cmd->add_option("--discovery-timeout", discovery->timeout_s, "discovery: seconds a group may take to match")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 3600.0));
  cmd->add_option("--discovery-out", discovery->out_dir, "discovery: folder for the peers' reports")->capture_default_str();
  cmd->add_option("--discovery-first-domain", discovery->domain, "discovery: the first group's DDS domain (each next one 3 on)")
      ->capture_default_str()
      ->check(CLI::Range(0, 226));
  // The peers: this program run once per participant (not for users).
  cmd->add_option("--discovery-peer-of", peer->participants)->group("")->check(CLI::Range(1, 1000));
  cmd->add_option("--discovery-peer-index", peer->index)->group("");
  cmd->add_option("--discovery-domain", peer->domain)->group("")->check(CLI::Range(0, 232));
  cmd->add_option("--discovery-report", peer->report)->group("");
}

void AddSecurityRecordOptions(CLI::App* cmd, BenchSecurityOptions* security, BenchRecordOptions* record) {
  cmd->add_option("--record-rounds", record->rounds, "record: interleaved rounds (medians over them)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  cmd->add_option("--record-out", record->out_dir, "record: folder for the runs and their recordings")->capture_default_str();
  cmd->add_option("--security-robots", security->robots, "security: follower processes")->capture_default_str()->check(CLI::Range(1, 100));
  cmd->add_option("--security-seconds", security->seconds, "security: each real-time run")->capture_default_str()->check(CLI::Range(1.0, 3600.0));
  cmd->add_option("--security-rounds", security->rounds, "security: interleaved rounds (medians over them)")->capture_default_str()->check(CLI::Range(1, 100));
  cmd->add_option("--security-dds", security->dds, "security: the DDS implementations to measure, each against itself")
      ->capture_default_str()
      ->check(CLI::IsMember({"fastdds", "cyclonedds"}))
      ->delimiter(',');
  cmd->add_option("--security-out", security->out_dir, "security: folder for the keystores and the runs' logs")->capture_default_str();
}

void AddBenchDdsOptions(CLI::App* cmd, BenchDdsOptions* dds) {
  cmd->add_option("--dds-robots", dds->robots, "dds: follower processes in the real-time runs");
  cmd->add_option("--dds-seconds", dds->seconds, "dds: length of each real-time run");
  cmd->add_option("--dds-lockstep-procs", dds->lockstep_procs, "dds: robot process counts for the lockstep table");
  cmd->add_option("--dds-hosted", dds->hosted, "dds: robots hosted in one process (0 skips the hosted table)");
  cmd->add_option("--dds-hosted-seconds", dds->hosted_seconds, "dds: each batched hosted lockstep run, simulated")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 3600.0));
  cmd->add_option("--dds-hosted-rt-seconds", dds->hosted_rt_seconds, "dds: each hosted real-time run (0 skips them)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 3600.0));
  cmd->add_flag("--dds-hosted-large", dds->hosted_large,
               "dds: also 10 x --dds-hosted robots across --dds-hosted-procs processes, lockstep (10 000 robots: about 3 GB "
               "and a minute)");
  cmd->add_option("--dds-hosted-procs", dds->hosted_procs, "dds: host processes for the rows across several")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  cmd->add_option("--dds-network", dds->network, "dds: follower network (default: the one shoal ships, share/shoal/data/follower.txtpb)");
  cmd->add_option("--dds-out", dds->out_dir, "dds: folder for the runs' logs");
  cmd->add_option("--dds-rt-priority", dds->rt_priority,
                  "dds: also run the real-time table under SCHED_FIFO at this priority (needs root)");
}

void AddFarmOptions(CLI::App* cmd, BenchFarmOptions* farm) {
  cmd->add_option("--farm-robots", farm->robots, "farm: robots asking at once")->capture_default_str()->check(CLI::Range(1, 1000));
  cmd->add_option("--farm-workers", farm->workers, "farm: worker counts for the throughput table")->capture_default_str();
  cmd->add_option("--farm-learner", farm->learner, "farm: the throughput table's learner")->capture_default_str();
  cmd->add_option("--farm-pairs", farm->pairs, "farm: pairs per uploaded memory")->capture_default_str()->check(CLI::Range(100, 200000));
  cmd->add_option("--farm-out", farm->out_dir, "farm: folder for the workers' logs and spools")->capture_default_str();
}

int RunBench(BenchOpts& o) {
  if (o.peer.participants > 0) {
    o.peer.dds = o.discovery.dds.empty() ? "fastdds" : o.discovery.dds.front();
    o.peer.timeout_s = o.discovery.timeout_s;
    return DiscoveryPeer(o.peer);
  }
  if (o.what == "discovery") BenchDiscovery(o.discovery);
  if (o.what == "ga" || o.what == "all") BenchGa(std::max(1, o.repeats), !o.no_peer, o.population, o.generations, o.steps);
  if (o.what == "sim" || o.what == "all") BenchSim(o.robots, o.robot_steps);
  if (o.what == "evaluate" || o.what == "all")
    BenchEvaluate(std::max(1, o.repeats), DataFile("data/follower.txtpb"));
  if (o.what == "learn" || o.what == "all") BenchLearn(std::max(1, o.repeats));
  if (o.what == "listener" || o.what == "all") BenchListener(std::max(1, o.repeats));
  if (o.what == "observer" || o.what == "all") BenchObserver(std::max(1, o.repeats));
  if (o.what == "dds") {
    if (o.dds.network.empty()) o.dds.network = DataFile("data/follower.txtpb");
    BenchDds(o.dds);
  }
  if (o.what == "security") {
    o.security.network = DataFile("data/follower.txtpb");
    BenchSecurity(o.security);
  }
  if (o.what == "record") {
    o.record.network = DataFile("data/follower.txtpb");
    BenchRecord(o.record);
  }
  if (o.what == "farm") {
    o.farm.repeats = std::max(1, o.repeats);
    BenchFarm(o.farm);
  }
  return 0;
}

}  // namespace

void AddBench(CLI::App& app, RunFn* run) {
  auto* cmd = app.add_subcommand("bench", "Benchmarks (print tables; no pass/fail): ga, sim, evaluate, learn, listener, observer, dds, farm, security, record, discovery");
  auto o = std::make_shared<BenchOpts>();
  cmd->add_option("what", o->what, "ga, sim, evaluate, learn, listener, observer, all (= all of these), dds (the distributed system; minutes) or farm "
                  "(the learning farm's latency and throughput; minutes), security (DDS-Security's cost; minutes), "
                  "record (a recorder's cost; a minute), discovery (participants finding each other at 20, 100 and 200; minutes)")
      ->check(CLI::IsMember({"ga", "sim", "evaluate", "learn", "listener", "observer", "all", "dds", "farm", "security", "record", "discovery"}));
  AddDiscoveryOptions(cmd, &o->discovery, &o->peer);
  AddSecurityRecordOptions(cmd, &o->security, &o->record);
  AddBenchDdsOptions(cmd, &o->dds);
  AddFarmOptions(cmd, &o->farm);
  cmd->add_option("--repeats", o->repeats, "Repetitions per GA measurement (median reported); farm: requests per learner");
  cmd->add_option("--population", o->population, "ga: population (the dissertation's 50)")->capture_default_str();
  cmd->add_option("--generations", o->generations, "ga: generations")->capture_default_str();
  cmd->add_option("--steps", o->steps, "Steps per fitness test");
  cmd->add_flag("--no-peer", o->no_peer, "Skip the DEAP peer");
  cmd->add_option("--robots", o->robots, "Formation sizes for the sim benchmark");
  cmd->add_option("--robot-steps", o->robot_steps, "Robot-steps per sim measurement");
  cmd->callback([o, run] { *run = [o] { return RunBench(*o); }; });
}

}  // namespace shoal::cli
