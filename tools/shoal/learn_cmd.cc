// shoal learn --algorithm NAME MEMORY -o NET: a controller from a recent
// memory (seed chapters 5-6), written with provenance.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "common/base/atomic_file.h"
#include "common/learn/cluster_graph.h"
#include "common/learn/learners.h"
#include "common/learn/onboard.h"
#include "common/learn/principle_parts.h"
#include "common/learn/reactive.h"
#include "common/learn/sensor_prediction.h"
#include "common/memory/memory_file.h"
#include "common/nn/network_file.h"
#include "tools/shoal/commands.h"
#include "tools/shoal/report.h"

namespace shoal::cli {
namespace {

struct LearnOpts {
  std::string algorithm, memory, out, training_set;
  learn::ReactiveParams reactive;
  learn::PrincipleParams parts;
  learn::ClusterGraphParams graph;
  learn::SensorPredictionParams prediction;
  std::string graph_out;
  bool no_mirror = false, quiet = false;
  std::string fitness;  // empty: the learner's default
  // Not given (GivenOptions): each learner's own default.
  int population = 0, generations = 200, stall = 0, hidden = 4, threads = 0;
  int situation_length = 0, stride = 0;
  std::set<std::string> given;
  bool seed_windows = false;
  uint64_t seed = 1;
};

int RunLearn(const LearnOpts& o) {
  // Everything that can be checked without the memory is checked first, so
  // that a bad option costs no GA run and names the option, not the file.
  if (nn::FormatForPath(o.out) == nn::NetworkFormat::kSeedText)
    throw std::runtime_error("-o " + o.out + ": expected a .pb or .txtpb file (other names mean the seed's text " +
                             "format, which cannot record the input transform)");
  // --situation-length and --stride mean the same for every learner that has
  // them; their defaults are each learner's own.
  learn::SensorPredictionParams prediction = o.prediction;
  learn::ClusterGraphParams graph = o.graph;
  learn::PrincipleParams parts = o.parts;
  if (o.given.count("--situation-length")) prediction.situation_length = graph.situation_length = o.situation_length;
  if (o.given.count("--stride")) parts.stride = graph.stride = o.stride;
  graph.path_steps = !o.seed_windows;
  prediction.seed = o.seed;
  if (o.algorithm == "reactive") o.reactive.Validate();
  else if (o.algorithm == "principle-parts") parts.Validate();
  else if (o.algorithm == "sensor-prediction") prediction.Validate();
  else if (o.algorithm == "cluster-graph") graph.Validate();
  if (o.hidden < 1) throw std::invalid_argument("--hidden " + std::to_string(o.hidden) + ": expected >= 1");
  if (o.given.count("--population") && o.population < 2)
    throw std::invalid_argument("--population " + std::to_string(o.population) + ": expected >= 2");
  if (o.given.count("--stall") && o.stall < 0) throw std::invalid_argument("--stall " + std::to_string(o.stall) + ": expected >= 0");
  if (!o.fitness.empty() && o.algorithm == "sensor-prediction")
    throw std::invalid_argument("--fitness " + o.fitness + ": sensor prediction's fitness is the predicted energy gain");
  const memory::MemoryFile mem = memory::LoadMemory(o.memory);
  const bool mirror = !o.no_mirror;
  learn::TrainingSet set;
  std::ostringstream what, params;
  std::string graph_json;
  learn::GrowParams gp = learn::DefaultGrow(o.algorithm);
  gp.hidden = o.hidden;
  if (o.given.count("--population")) gp.ga.population = o.population;
  gp.ga.generations = o.generations;
  if (o.given.count("--stall")) gp.ga.stall_generations = o.stall;
  gp.ga.seed = o.seed;
  gp.ga.Validate();
  try {
    if (o.algorithm == "reactive") {
      learn::ReactiveParams p = o.reactive;
      p.mirror = mirror;
      learn::ReactiveStats st;
      set = learn::ReactiveSet(mem.pairs, p, &st);
      gp.fitness = learn::DefaultFitness(o.algorithm);
      what << "intensity filter (energy change of " << 100 * p.threshold << " % over " << p.step << " pairs): "
           << st.positive << " positive, " << st.negative << " negative, " << st.neutral << " neutral, "
           << st.action_changed << " skipped (action changed within the step)"
           << (mirror ? ", " + std::to_string(st.mirrored) + " mirrored" : "") << "\n";
      params << "threshold=" << p.threshold << " step=" << p.step << " positives_only=" << p.positives_only;
    } else if (o.algorithm == "onboard-estimation") {
      if (mem.header.controller != "teach")
        std::cerr << "shoal: warning: " << o.memory << " was recorded under '" << mem.header.controller
                  << "', not by a teacher (shoal explore --teach): its actions are what the robot did, not sector labels\n";
      learn::OnboardStats st;
      set = learn::OnboardSet(mem.pairs, {mirror}, &st);
      gp.fitness = learn::Fitness::kPercentPerClass;
      what << "onboard estimation: samples labelled source left " << st.per_sector[0] << ", front " << st.per_sector[1]
           << ", right " << st.per_sector[2] << (mirror ? "; " + std::to_string(st.mirrored) + " mirrored" : "") << "\n";
      params << "teacher=" << mem.header.scenario;
    } else if (o.algorithm == "sensor-prediction") {
      learn::SensorPredictionParams p = prediction;
      p.mirror = mirror;
      learn::SensorPredictionStats st;
      set = learn::SensorPredictionSet(mem.pairs, p, &st);
      gp.fitness = learn::Fitness::kReward;
      what << "sensor prediction: " << st.situations << " situations of " << p.situation_length << " pairs "
           << p.step << " apart -> Kohonen codebook of " << p.codebook_size << " (mean quantisation error "
           << Fixed(st.quantisation_error, 3) << ")" << (mirror ? " + " + std::to_string(st.mirrored) + " mirrored" : "")
           << "; the largest predicted energy gain is left in " << st.best_action[0] << ", straight in "
           << st.best_action[1] << ", right in " << st.best_action[2] << " elements\n";
      params << "codebook_size=" << p.codebook_size << " situation_length=" << p.situation_length << " step=" << p.step
             << " epochs=" << p.epochs << " learning_rate=" << p.learning_rate << " neighbourhood=" << p.neighbourhood;
    } else if (o.algorithm == "cluster-graph") {
      learn::ClusterGraphParams p = graph;
      p.mirror = mirror;
      learn::ClusterGraphStats st;
      learn::ClusterGraph g;
      set = learn::ClusterGraphSet(mem.pairs, p, &g, &st);
      gp.fitness = learn::Fitness::kPercentPerClass;
      size_t on_path = 0;
      for (const auto& n : g.nodes) on_path += n.on_path;
      const auto& goal = g.nodes[static_cast<size_t>(g.goals.front())];
      what << "cluster graph: " << st.situations << " situations of " << p.situation_length << " pairs -> "
           << g.nodes.size() << " clusters (RBF " << p.rbf_threshold << "); goal cluster " << g.goals.front()
           << " (L " << Fixed(goal.left, 2) << ", R " << Fixed(goal.right, 2) << ", I " << Fixed(goal.intensity, 3)
           << ", straight); " << on_path << " clusters on shortest paths to it; " << st.windows << " windows: "
           << st.windows_mixed_action << " changed action" << (p.path_steps ? " (not along a path)" : "") << ", "
           << st.windows_off_path << " off the paths"
           << (p.path_steps ? ", " + std::to_string(st.path_steps) + " path steps of mixed action kept" : "")
           << (mirror ? ", " + std::to_string(st.mirrored) + " mirrored" : "") << "\n";
      params << "situation_length=" << p.situation_length << " rbf_threshold=" << p.rbf_threshold
             << " goal_cluster=" << g.goals.front() << " goal_intensity=" << p.goal_intensity << " balance=" << p.balance
             << " path_steps=" << p.path_steps << " stride=" << p.stride
             << " paths=" << (g.paths.length.empty() ? "breadth-first" : "floyd-warshall");
      if (!o.graph_out.empty()) graph_json = g.Json();
    } else {
      learn::PrincipleParams p = parts;
      p.mirror = mirror;
      learn::PrincipleStats st;
      std::vector<learn::PartRun> runs;
      set = learn::PrincipleSet(mem.pairs, p, &runs, &st);
      gp.fitness = learn::Fitness::kPercentPerClass;
      what << "principle parts (runs of >= " << p.min_run << " pairs): rising " << st.runs[0] << ", stable "
           << st.runs[1] << ", dropping " << st.runs[2] << " (" << st.dropping_borrowed << " borrowed an action, "
           << st.dropping_unused << " unused), fluctuating " << st.runs[3]
           << (mirror ? "; " + std::to_string(st.mirrored) + " mirrored examples" : "") << "\n";
      params << "history=" << p.history << " min_run=" << p.min_run << " trend_window=" << p.trend_window
             << " stable_band=" << p.stable_band << " borrow_gap=" << p.borrow_gap << " stride=" << p.stride
             << " dropping_any_action=" << p.dropping_any_action;
    }
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(o.memory + ": " + e.what());
  }
  if (o.fitness == "share") gp.fitness = learn::Fitness::kFraction;
  if (o.fitness == "per-class") gp.fitness = learn::Fitness::kPercentPerClass;
  params << " fitness=" << (gp.fitness == learn::Fitness::kFraction ? "share" : gp.fitness == learn::Fitness::kReward ? "reward" : "per-class");
  params << " mirror=" << mirror << " population=" << gp.ga.population << " generations=" << gp.ga.generations
         << " stall=" << gp.ga.stall_generations << " hidden=" << gp.hidden;
  const auto n = set.per_action();
  std::cout << o.memory << ": " << mem.pairs.size() << " pairs recorded under '" << mem.header.controller << "'\n"
            << what.str() << "training set: " << set.examples.size() << " examples (left " << n[0] << ", straight "
            << n[1] << ", right " << n[2] << ", negative " << set.negatives() << "; " << set.history
            << " reading(s) of " << set.reading_size << " values each)\n";
  // A teacher's samples carry sector labels, not actions the robot took.
  std::span<const memory::SensorActionPair> taken(mem.pairs);
  if (o.algorithm == "onboard-estimation") taken = {};
  for (const auto& w : learn::Completeness(set, mirror, taken)) std::cerr << "shoal: warning: " << w << "\n";
  if (set.examples.empty())
    throw std::runtime_error(o.memory + ": no training examples: the memory holds nothing this learner can use; explore longer");

  ThreadPool pool(o.threads);
  const bool tty = !o.quiet && isatty(STDERR_FILENO);
  const auto t0 = std::chrono::steady_clock::now();
  auto progress = [&](const ga::GenerationStats& st) {
    if (tty) {
      const int width = 30, done = (st.generation + 1) * width / std::max(1, o.generations);
      std::fprintf(stderr, "\r[%.*s%*s] generation %3d  best %.3f  mean %.3f ", done, "##############################",
                   width - done, "", st.generation, st.best, st.mean);
    }
  };
  const learn::GrowResult r = learn::GrowNetwork(set, gp, pool, progress);
  if (tty) std::fprintf(stderr, "\n");
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nn::Provenance prov;
  prov.learner = o.algorithm;
  prov.parameters = params.str();
  prov.seed = o.seed;
  prov.fitness = r.score;
  prov.fitness_kind = gp.fitness == learn::Fitness::kFraction ? "share of examples right"
                      : gp.fitness == learn::Fitness::kReward ? "predicted energy gain, 0 worst .. 1 best"
                                                              : "mean share right per action";
  prov.version = 1;
  prov.created_utc = NowUtc();
  nn::SaveNetwork(o.out, r.network, prov);
  if (!o.training_set.empty()) WriteFileAtomic(o.training_set, learn::TrainingSetCsv(set));
  if (!o.graph_out.empty()) WriteFileAtomic(o.graph_out, graph_json);
  auto pct = [](double v) { return std::isnan(v) ? std::string("-") : Fixed(100 * v, 1) + " %"; };
  std::cout << "GA: " << r.ga.history.size() << " generations" << (r.ga.stalled ? " (stopped: no better for " + std::to_string(gp.ga.stall_generations) + ")" : "")
            << ", " << Fixed(wall, 2) << " s; the network gets " << pct(r.score) << " (left " << pct(r.per_action[0])
            << ", straight " << pct(r.per_action[1]) << ", right " << pct(r.per_action[2])
            << (std::isnan(r.negatives) ? std::string() : ", negatives avoided " + pct(r.negatives)) << ")\n"
            << "network: " << o.out << " (" << r.network.shape().inputs << "-" << r.network.shape().hidden
            << "-3 winner-take-all, relative inputs)\n";
  return 0;
}

}  // namespace

void AddLearn(CLI::App& app, RunFn* run) {
  auto* cmd = app.add_subcommand(
      "learn", "Learn a follower from a recent memory (§4.2.3 onboard estimation, §5.3 reactive, §5.5.1 principle parts, "
               "§6.2 sensor prediction, §6.3 cluster graph)");
  auto o = std::make_shared<LearnOpts>();
  cmd->add_option("--algorithm", o->algorithm,
                  "onboard-estimation (samples from shoal explore --teach), reactive, principle-parts, sensor-prediction or "
                  "cluster-graph")
      ->required()
      ->check(CLI::IsMember({"onboard-estimation", "reactive", "principle-parts", "sensor-prediction", "cluster-graph"}));
  cmd->add_option("--situation-length", o->situation_length,
                  "sensor prediction, cluster graph: pairs per situation (default 4; cluster graph 6)");
  cmd->add_option("--situation-step", o->prediction.step, "sensor prediction: ticks between a situation's pairs (default 7)");
  cmd->add_option("--codebook-size", o->prediction.codebook_size, "sensor prediction: Kohonen codebook elements (default 128)");
  cmd->add_option("--epochs", o->prediction.epochs, "sensor prediction: Kohonen passes over the situations (default 20)");
  cmd->add_option("--learning-rate", o->prediction.learning_rate, "sensor prediction: Kohonen rate at the start (default 0.5)");
  cmd->add_option("--neighbourhood", o->prediction.neighbourhood, "sensor prediction: Kohonen radius at the start (default: codebook / 4)");
  cmd->add_option("--rbf-threshold", o->graph.rbf_threshold, "cluster graph: a new cluster below this RBF value (default 0.9)");
  cmd->add_option("--goal-cluster", o->graph.goal_cluster, "cluster graph: the goal cluster (default: the seed's rule)");
  cmd->add_option("--goal-intensity", o->graph.goal_intensity, "cluster graph: intensity the goal should have (default: the memory's mean)");
  cmd->add_option("--graph", o->graph_out, "cluster graph: write the graph (nodes, edges, goal) as JSON");
  cmd->add_option("--floyd-max-clusters", o->graph.floyd_max_clusters,
                  "cluster graph: above this many clusters a breadth-first search toward the goal replaces "
                  "Floyd-Warshall (default 1000)");
  cmd->add_flag("--seed-windows", o->seed_windows,
                "cluster graph: only windows of one action, as the seed (default: also windows of mixed action that the "
                "memory left along a shortest path to the goal)");
  cmd->add_option("memory", o->memory, "Memory file (shoal explore, shoal-robot --save-memory)")->required();
  cmd->add_option("-o,--out", o->out, "Network file to write (.pb or .txtpb)")->required();
  cmd->add_option("--threshold", o->reactive.threshold, "reactive: energy change that counts (default 0.2)");
  cmd->add_option("--step", o->reactive.step, "reactive: pairs between T(0) and T(1) (default 10)");
  cmd->add_flag("--positives-only", o->reactive.positives_only, "reactive: drop the negative set");
  cmd->add_option("--history", o->parts.history, "principle parts: readings the network sees (default 6)");
  cmd->add_option("--min-run", o->parts.min_run, "principle parts: shortest usable run (default 16)");
  cmd->add_option("--trend-window", o->parts.trend_window, "principle parts: pairs over which the trend is judged (default 5)");
  cmd->add_option("--stable-band", o->parts.stable_band, "principle parts: relative change counted as stable (default 0.01)");
  cmd->add_option("--stride", o->stride, "principle parts, cluster graph: use every n-th window position (default 4)");
  cmd->add_option("--borrow-gap", o->parts.borrow_gap, "principle parts: pairs between a dropping run and the rising run it borrows from (default 16)");
  cmd->add_flag("--dropping-any-action,!--one-action-dropping", o->parts.dropping_any_action,
                "principle parts: cut dropping runs by the trend alone, whatever the actions in them (the default); "
                "--one-action-dropping: one action throughout, as the seed");
  cmd->add_flag("--no-mirror", o->no_mirror, "Do not add mirrored examples (§5.4)");
  cmd->add_option("--population", o->population, "GA population (default 30; sensor prediction 60; reactive, principle parts and cluster graph 100)");
  cmd->add_option("--generations", o->generations, "GA generations at most (default 200)");
  cmd->add_option("--stall", o->stall,
                  "Stop after this many generations without a better network (0: never; default 50; sensor prediction, reactive, principle parts and cluster graph 100)");
  cmd->add_option("--fitness", o->fitness,
                  "per-class (mean share right per action, §5.5.1; the default) or share (of all examples, as the seed's "
                  "§5.3 reactive learner); not sensor prediction")
      ->check(CLI::IsMember({"per-class", "share"}));
  cmd->add_option("--hidden", o->hidden, "Hidden nodes (default 4)");
  cmd->add_option("--seed", o->seed, "GA seed");
  cmd->add_option("--threads", o->threads, "Fitness threads (0 = all cores; the result does not depend on it)");
  cmd->add_option("--training-set", o->training_set, "Also write the training set as CSV");
  cmd->add_flag("--quiet", o->quiet, "No progress bar");
  cmd->callback([o, run, cmd] {
    o->given = GivenOptions(*cmd);
    *run = [o] { return RunLearn(*o); };
  });
}

}  // namespace shoal::cli
