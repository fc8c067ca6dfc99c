// shoal learn --algorithm NAME MEMORY -o NET: a follower from a recent
// memory (the dissertation's chapters 4-6), written with provenance. The
// learners, their settings and defaults are common/learn/registry.h's.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iostream>

#include "common/base/atomic_file.h"
#include "common/learn/registry.h"
#include "common/memory/memory_file.h"
#include "common/nn/network_file.h"
#include "tools/shoal/commands.h"
#include "tools/shoal/learner_flags.h"
#include "tools/shoal/report.h"

namespace shoal::cli {
namespace {

struct LearnOpts {
  std::string algorithm, memory, out, training_set, graph_out, fitness, scenario;
  LearnerFlags learner;
  learn::GrowParams grow;  // population and stall: the learner's own unless given
  int threads = 0;
  bool quiet = false, list = false;
  std::set<std::string> given;
};

// The learner's GA with what the command line gave; every check before the
// memory is read, so a bad option costs no GA run and names the option.
learn::GrowParams GrowFor(const LearnOpts& o, const learn::Learner& l) {
  if (nn::FormatForPath(o.out) == nn::NetworkFormat::kDissertationText)
    throw std::runtime_error("-o " + o.out + ": expected a .pb or .txtpb file (other names mean the dissertation's " +
                             "text format, which cannot record the input transform)");
  learn::GrowParams gp = l.grow;
  gp.hidden = o.grow.hidden;
  gp.ga.generations = o.grow.ga.generations;
  gp.ga.seed = o.grow.ga.seed;
  if (o.given.count("--population")) gp.ga.population = o.grow.ga.population;
  if (o.given.count("--stall")) gp.ga.stall_generations = o.grow.ga.stall_generations;
  if (o.given.count("--balance")) gp.class_balance = o.grow.class_balance;
  if (o.given.count("--restarts")) gp.restarts = o.grow.restarts;
  if (!o.fitness.empty()) {
    if (gp.fitness == learn::Fitness::kReward)
      throw std::invalid_argument("--fitness " + o.fitness + ": sensor prediction's fitness is the predicted energy gain");
    gp.fitness = learn::ParseFitness(o.fitness);
  }
  if (gp.hidden < 1) throw std::invalid_argument("--hidden " + std::to_string(gp.hidden) + ": expected >= 1");
  if (gp.ga.population < 2) throw std::invalid_argument("--population " + std::to_string(gp.ga.population) + ": expected >= 2");
  if (gp.ga.stall_generations < 0)
    throw std::invalid_argument("--stall " + std::to_string(gp.ga.stall_generations) + ": expected >= 0");
  if (!(gp.class_balance >= 0 && gp.class_balance <= 1))
    throw std::invalid_argument("--balance " + TextNumber(gp.class_balance) + ": expected 0 to 1");
  if (gp.class_balance > 0 && gp.fitness != learn::Fitness::kPercentPerClass)
    throw std::invalid_argument("--balance " + TextNumber(gp.class_balance) +
                                ": weighs the classes of the per-class fitness only, not " + learn::FitnessName(gp.fitness));
  if (gp.restarts < 1 || gp.restarts > 64)
    throw std::invalid_argument("--restarts " + std::to_string(gp.restarts) + ": expected 1 to 64");
  gp.ga.Validate();
  return gp;
}

int ListLearners() {
  std::vector<std::vector<std::string>> rows = {{"learner", "section", "learns from", "GA population", "fitness", "what it does"}};
  for (const learn::Learner& l : learn::Learners())
    rows.push_back({l.name, l.section,
                    l.input == learn::LearnerInput::kTeacherSamples ? "teacher's samples"
                    : l.input == learn::LearnerInput::kSimModel     ? "a fitted model (farm only)"
                                                                    : "recent memory",
                    std::to_string(l.grow.ga.population), learn::FitnessName(l.grow.fitness), l.description});
  PrintTable(rows);
  return 0;
}

void PrintSet(const LearnOpts& o, const memory::MemoryFile& mem, const learn::BuiltSet& b) {
  const auto n = b.set.per_action();
  std::cout << o.memory << ": " << mem.pairs.size() << " pairs recorded under '" << mem.header.controller << "'\n"
            << b.summary << "training set: " << b.set.examples.size() << " examples (left " << n[0] << ", straight "
            << n[1] << ", right " << n[2] << ", negative " << b.set.negatives() << "; " << b.set.history
            << " reading(s) of " << b.set.reading_size << " values each)\n";
}

void PrintGrown(const LearnOpts& o, const learn::GrowParams& gp, const learn::GrowResult& r, double wall) {
  auto pct = [](double v) { return std::isnan(v) ? std::string("-") : Fixed(100 * v, 1) + " %"; };
  std::cout << "GA: " << r.ga.history.size() << " generations"
            << (r.ga.stalled ? " (stopped: no better for " + std::to_string(gp.ga.stall_generations) + ")" : "")
            << ", " << Fixed(wall, 2) << " s; the network gets " << pct(r.score) << " (left " << pct(r.per_action[0])
            << ", straight " << pct(r.per_action[1]) << ", right " << pct(r.per_action[2])
            << (std::isnan(r.negatives) ? std::string() : ", negatives avoided " + pct(r.negatives)) << ")\n"
            << "network: " << o.out << " (" << r.network.shape().inputs << "-" << r.network.shape().hidden
            << "-3 winner-take-all, relative inputs)\n";
}

ga::ProgressFn ProgressBar(bool on, int generations) {
  if (!on) return {};
  return [generations](const ga::GenerationStats& st) {
    const int width = 30, done = (st.generation + 1) * width / std::max(1, generations);
    std::fprintf(stderr, "\r[%.*s%*s] generation %3d  best %.3f  mean %.3f ", done, "##############################",
                 width - done, "", st.generation, st.best, st.mean);
  };
}

int RunLearn(const LearnOpts& o) {
  if (o.list) return ListLearners();
  if (o.algorithm.empty() || o.memory.empty() || o.out.empty())
    throw std::invalid_argument("give --algorithm NAME, a memory file and -o NET.pb (or --list)");
  const learn::Learner& l = learn::FindLearner(o.algorithm);
  const learn::GrowParams gp = GrowFor(o, l);
  LoadedScenario s = LoadScenario(o.scenario);
  learn::LearnerParams params = o.learner.Params(config::ToLearnerParams(s.msg.learn(), s.source->Nested(s.msg, "learn")));
  params.sensor_prediction.seed = gp.ga.seed;
  l.validate(params);
  const memory::MemoryFile mem = memory::LoadMemory(o.memory);
  const learn::LearnInput input{mem.pairs, &mem.header, o.memory};
  learn::BuiltSet built;
  try {
    built = learn::BuildSet(l, input, params);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(o.memory + ": " + e.what());
  }
  PrintSet(o, mem, built);
  for (const auto& w : learn::InputWarnings(l, input, built.set, params.mirror)) std::cerr << "shoal: warning: " << w << "\n";
  learn::RequireExamples(input, built.set, built.hint);
  ThreadPool pool(o.threads);
  const bool tty = !o.quiet && isatty(STDERR_FILENO);
  const auto t0 = std::chrono::steady_clock::now();
  const learn::GrowResult r = learn::GrowNetwork(built.set, gp, pool, ProgressBar(tty, gp.ga.generations));
  if (tty) std::fprintf(stderr, "\n");
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nn::SaveNetwork(o.out, r.network, learn::LearnedProvenance(l, built, gp, r, params.mirror));
  if (!o.training_set.empty()) WriteFileAtomic(o.training_set, learn::TrainingSetCsv(built.set));
  if (!o.graph_out.empty() && built.graph) WriteFileAtomic(o.graph_out, built.graph->Json());
  PrintGrown(o, gp, r, wall);
  return 0;
}

}  // namespace

void AddLearn(CLI::App& app, RunFn* run) {
  auto* cmd = app.add_subcommand("learn", "Learn a follower from a recent memory (shoal learn --list: the learners)");
  auto o = std::make_shared<LearnOpts>();
  o->grow.ga.generations = 200;
  std::vector<std::string> names;
  for (const auto& l : learn::Learners())
    if (l.input != learn::LearnerInput::kSimModel) names.push_back(l.name);  // ga-sim runs on the farm
  cmd->add_option("--algorithm", o->algorithm, learn::JoinNames(names))->check(CLI::IsMember(names));
  cmd->add_flag("--list", o->list, "List the learners: what each learns from, its section of the dissertation, its GA");
  cmd->add_option("memory", o->memory, "Memory file (shoal explore, shoal-robot --save-memory)");
  cmd->add_option("-o,--out", o->out, "Network file to write (.pb or .txtpb)");
  cmd->add_option("--scenario", o->scenario, "Take the learners' settings from this scenario's learn { } section; flags given win");
  cmd->add_option("--graph", o->graph_out, "cluster graph: write the graph (nodes, edges, goal) as JSON");
  o->learner.AddTo(cmd);
  cmd->add_option("--population", o->grow.ga.population, "GA population (default: the learner's, shoal learn --list)");
  cmd->add_option("--generations", o->grow.ga.generations, "GA generations at most")->capture_default_str();
  cmd->add_option("--stall", o->grow.ga.stall_generations,
                  "Stop after this many generations without a better network (0: never; default: the learner's, 50 or 100)");
  cmd->add_option("--fitness", o->fitness,
                  "per-class (mean share right per action, §5.5.1; the default) or share (of all examples, as the "
                  "dissertation's §5.3 reactive learner); not sensor prediction")
      ->check(CLI::IsMember({"per-class", "share"}));
  cmd->add_option("--hidden", o->grow.hidden, "Hidden nodes")->capture_default_str();
  cmd->add_option("--balance", o->grow.class_balance,
                  "per-class fitness: weight of the worst class against the mean (0..1; default: the learner's, "
                  "shoal learn --list)");
  cmd->add_option("--restarts", o->grow.restarts,
                  "independent GA runs, the best score kept (default: the learner's, shoal learn --list)");
  cmd->add_option("--seed", o->grow.ga.seed, "GA seed (and sensor prediction's Kohonen map)")->capture_default_str();
  cmd->add_option("--threads", o->threads, "Fitness threads (0 = all cores; the result does not depend on it)");
  cmd->add_option("--training-set", o->training_set, "Also write the training set as CSV");
  cmd->add_flag("--quiet", o->quiet, "No progress bar");
  cmd->callback([o, run, cmd] {
    o->given = GivenOptions(*cmd);
    *run = [o] { return RunLearn(*o); };
  });
}

}  // namespace shoal::cli
