// shoal qlearn: the Q-learning comparator, learning online in the simulator.
// shoal study: the seed's Table 7.1 extended with measurements — every
//   learner, from its own memory per seed, judged on the two-lap course — and
//   sample efficiency: robot-seconds of experience each way of
//   learning needs before its follower holds the two-lap course as well as
//   classic logic: within 10 % of its mean distance, no leader lost, course
//   completed on every evaluation seed, and — because the stop-when-loud rule
//   alone holds the distance of any follower that keeps up — re-aligned after
//   every turn with a mean course difference within 1.5 x classic logic's.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "common/base/atomic_file.h"
#include "common/base/parallel.h"
#include "common/control/explorers.h"
#include "common/evaluate/evaluate.h"
#include "common/evaluate/explore.h"
#include "common/evaluate/teach.h"
#include "common/learn/learners.h"
#include "common/learn/onboard.h"
#include "common/learn/qlearning.h"
#include "common/train/sim_task.h"
#include "tools/shoal/commands.h"
#include "tools/shoal/report.h"

namespace shoal::cli {
namespace {

using nlohmann::json;

struct Judged {
  bool ok = false;
  int completed = 0, lost = 0, not_realigned = 0;
  double mean_distance = 0, course_diff = 0;  // medians over seeds
};

struct Reference {
  double distance = 0, course_diff = 0;  // 0: no criterion (judging the reference itself)
};

// The two-lap test over `seeds` evaluation seeds.
Judged Judge(const evaluate::EvaluationParams& base, int seeds,
             const std::function<std::unique_ptr<control::Controller>()>& make, const Reference& ref) {
  Judged j;
  std::vector<double> d, cd;
  for (int k = 0; k < seeds; ++k) {
    evaluate::EvaluationParams p = base;
    p.seed = base.seed + static_cast<uint64_t>(k);
    p.record = false;
    auto c = make();
    const auto r = evaluate::Evaluate(p, *c);
    j.completed += r.completed;
    j.lost += r.lost_events;
    j.not_realigned += r.turns_not_realigned;
    d.push_back(r.mean_distance);
    cd.push_back(r.mean_abs_course_diff);
  }
  j.mean_distance = Median(d);
  j.course_diff = Median(cd);
  j.ok = j.completed == seeds && j.lost == 0 && j.not_realigned == 0 &&
         (ref.distance <= 0 || (j.mean_distance <= 1.1 * ref.distance && j.course_diff <= 1.5 * ref.course_diff));
  return j;
}

struct StudyOpts {
  std::string out = "reports/study";
  std::string part = "all";
  int table_seeds = 10, eval_seeds = 10;
  double memory_seconds = 100, q_seconds = 800;
  std::vector<std::string> only;  // table: these learners only
  std::vector<double> budgets = {5, 10, 20, 40, 70, 100};
  std::vector<double> q_budgets = {50, 100, 200, 400, 800, 1600};
  std::vector<int> ga_generations = {1, 2, 5, 10, 25, 50, 100, 200};
  int seeds = 5;
  uint64_t seed = 1;
  int threads = 0;
};

// What both parts of the study work from: the built-in scenario's two-lap
// test, controller settings, chapter-3 training, and one thread pool.
struct StudyContext {
  evaluate::EvaluationParams eval;
  control::ControllerSettings settings;
  train::TrainParams train;
  control::BodyLimits body;
  ThreadPool pool;
  explicit StudyContext(int threads) : pool(threads) {
    LoadedScenario s = LoadScenario("");
    const config::Source esrc = s.source->Nested(s.msg, "evaluate");
    eval = config::ToEvaluationParams(s.msg.evaluate(), esrc);
    settings = config::ToControllerSettings(s.msg.evaluate().controller(), esrc);
    train = config::ToTrainParams(s.msg.train(), s.source->Nested(s.msg, "train"));
    body = control::BodyLimits::From(eval.sim);
  }
  // `seconds` of purposeful-but-random exploration around a stationary source.
  std::vector<memory::SensorActionPair> Memory(double seconds, uint64_t seed) const {
    evaluate::ExploreParams ep;
    ep.sim = eval.sim;
    ep.sim.collisions = false;
    ep.seconds = seconds;
    ep.seed = seed;
    control::PurposefulRandomExplorer explorer(settings.explorer, body, Rng::Derive(seed, 0x6578706cULL, 1));
    return evaluate::Explore(ep, explorer).pairs;
  }
};

json RunEfficiency(const StudyOpts& o, StudyContext& ctx) {
  const evaluate::EvaluationParams& eval = ctx.eval;
  const control::ControllerSettings& settings = ctx.settings;
  const control::BodyLimits& body = ctx.body;
  ThreadPool& pool = ctx.pool;
  const Judged classic = Judge(eval, o.seeds, [&] { return std::make_unique<control::ClassicLogicController>(settings.classic, body); }, {});
  const Reference reference{classic.mean_distance, classic.course_diff};
  std::cout << "reference: classic logic, median mean distance " << Fixed(reference.distance, 3) << " m, mean |course diff| "
            << Fixed(reference.course_diff, 2) << " deg over " << o.seeds
            << " seeds; a follower passes when it completes every seed without losing the leader, re-aligns after every "
               "turn, within " << Fixed(1.1 * reference.distance, 3) << " m and " << Fixed(1.5 * reference.course_diff, 2) << " deg\n";
  json rows = json::array();
  std::vector<std::vector<std::string>> table = {{"learner", "robot-seconds tried", "passed at [robot-s]", "mean dist there [m]", "learning wall, all budgets [s]"}};
  auto record = [&](const std::string& name, const std::vector<std::pair<double, Judged>>& curve, double wall) {
    double first = -1, dist = 0;
    json pts = json::array();
    std::string tried;
    for (const auto& [t, j] : curve) {
      pts.push_back({{"robot_seconds", t}, {"passed", j.ok}, {"completed", j.completed}, {"lost", j.lost},
                     {"turns_not_realigned", j.not_realigned}, {"mean_distance_m", j.mean_distance},
                     {"mean_abs_course_diff_deg", j.course_diff}});
      tried += (tried.empty() ? "" : " ") + Fixed(t, 0) + (j.ok ? "+" : "-");
      if (j.ok && first < 0) first = t, dist = j.mean_distance;
    }
    rows.push_back({{"learner", name}, {"passed_at_robot_seconds", first < 0 ? json(nullptr) : json(first)}, {"curve", pts}, {"learning_wall_s", wall}});
    table.push_back({name, tried, first < 0 ? "not within the budgets" : Fixed(first, 0), first < 0 ? "-" : Fixed(dist, 3), Fixed(wall, 2)});
    return first;
  };

  // Memory learners: explore T s with purposeful-but-random, learn, judge.
  std::map<std::string, std::vector<std::pair<double, Judged>>> curves;
  std::map<std::string, double> walls;
  for (double t : o.budgets) {
    const auto memory = ctx.Memory(t, o.seed);
    for (const std::string& name : learn::MemoryLearners()) {
      learn::GrowParams gp = learn::DefaultGrow(name);
      gp.ga.seed = o.seed;
      learn::TrainingSet set;
      try {
        set = learn::DefaultSet(name, memory, &gp.fitness);
      } catch (const std::invalid_argument&) {
        curves[name].push_back({t, Judged{}});  // too little memory for this learner
        continue;
      }
      if (set.examples.empty()) {
        curves[name].push_back({t, Judged{}});
        continue;
      }
      const auto t0 = std::chrono::steady_clock::now();
      auto net = std::make_shared<const nn::Network>(learn::GrowNetwork(set, gp, pool).network);
      walls[name] += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      curves[name].push_back({t, Judge(eval, o.seeds, [&] { return std::make_unique<control::NetworkController>(net, body, settings.network); }, reference)});
    }
  }
  for (const auto& [name, c] : curves) record(name, c, walls[name]);

  // Q-learning: online, every step physical.
  {
    learn::QLearnParams qp;
    qp.sim = eval.sim;
    qp.sim.collisions = false;
    qp.seconds = o.q_budgets.back();
    qp.seed = o.seed;
    std::vector<std::pair<double, Judged>> curve;
    size_t next = 0;
    const auto t0 = std::chrono::steady_clock::now();
    double judge_wall = 0;
    learn::QLearnOnline(qp, [&](const learn::QTable& table, double seconds) {
      if (next >= o.q_budgets.size() || seconds + 1e-9 < o.q_budgets[next]) return;
      ++next;
      const auto j0 = std::chrono::steady_clock::now();
      curve.push_back({seconds, Judge(eval, o.seeds, [&] { return std::make_unique<learn::QPolicyController>(table, qp.states, qp, body); }, reference)});
      judge_wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - j0).count();
    }, o.q_budgets.front() > 10 ? 10 : o.q_budgets.front());
    record("q-learning", curve, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() - judge_wall);
  }

  // The chapter-3 GA: every fitness test is a trial run, counted as if physical.
  {
    const train::TrainParams& base = ctx.train;
    std::vector<std::pair<double, Judged>> curve;
    double wall = 0;
    for (int g : o.ga_generations) {
      train::TrainParams p = base;
      p.ga.generations = g;
      p.ga.stall_generations = 0;
      p.ga.seed = o.seed;
      const auto t0 = std::chrono::steady_clock::now();
      const train::TrainResult r = train::GrowController(p, pool);
      wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      // Expected steps per test: uniform in [min, max].
      const double robot_s = static_cast<double>(r.ga.evaluations) * p.task.tests * 0.5 * (p.task.min_steps + p.task.max_steps) * p.task.sim.dt;
      auto net = std::make_shared<const nn::Network>(r.best);
      curve.push_back({robot_s, Judge(eval, o.seeds, [&] { return std::make_unique<control::NetworkController>(net, body, settings.network); }, reference)});
    }
    record("chapter-3 GA (trials)", curve, wall);
  }
  std::cout << "\nSample efficiency: robot-seconds of experience until a follower matches classic logic\n";
  PrintTable(table);
  std::cout << "(+ passed, - not; memory learners: seconds of purposeful exploration; Q-learning: seconds of online "
               "experience; GA: evaluations x tests x expected steps, as if every trial ran on the robot)\n";
  return {{"reference_mean_distance_m", reference.distance}, {"reference_course_diff_deg", reference.course_diff},
          {"seeds", o.seeds}, {"learners", rows}};
}

// One row of Table 7.1: what the learner is, and what it makes per seed.
struct Made {
  std::function<std::unique_ptr<control::Controller>()> make;
  double robot_seconds = 0, wall = 0;
};
struct Learner {
  std::string name, type, human, physical, data;
  std::function<Made(uint64_t seed)> learn;
};

json RunTable(const StudyOpts& o, StudyContext& ctx) {
  const evaluate::EvaluationParams& eval = ctx.eval;
  const control::ControllerSettings& settings = ctx.settings;
  const train::TrainParams& train_base = ctx.train;
  const control::BodyLimits& body = ctx.body;
  ThreadPool& pool = ctx.pool;
  using Clock = std::chrono::steady_clock;
  auto since = [](Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  auto grown = [&](const std::string& name, const learn::TrainingSet& set, learn::Fitness f, uint64_t seed, double robot_s,
                   Clock::time_point t0) {
    learn::GrowParams gp = learn::DefaultGrow(name);
    gp.ga.seed = seed;
    gp.fitness = f;
    auto net = std::make_shared<const nn::Network>(learn::GrowNetwork(set, gp, pool).network);
    return Made{[&, net] { return std::make_unique<control::NetworkController>(net, body, settings.network); }, robot_s,
                since(t0)};
  };
  std::vector<Learner> learners;
  learners.push_back({"classic logic", "none (hand-written)", "designer", "no", "-", [&](uint64_t) {
                        return Made{[&] { return std::make_unique<control::ClassicLogicController>(settings.classic, body); }, 0, 0};
                      }});
  learners.push_back({"chapter-3 GA", "unsupervised", "no", "yes", "physical trials", [&](uint64_t seed) {
                        train::TrainParams p = train_base;
                        p.ga.seed = seed;
                        const auto t0 = Clock::now();
                        const train::TrainResult r = train::GrowController(p, pool);
                        const double robot_s = static_cast<double>(r.ga.evaluations) * p.task.tests * 0.5 *
                                               (p.task.min_steps + p.task.max_steps) * p.task.sim.dt;
                        auto net = std::make_shared<const nn::Network>(r.best);
                        return Made{[&, net] { return std::make_unique<control::NetworkController>(net, body, settings.network); },
                                    robot_s, since(t0)};
                      }});
  learners.push_back({"onboard estimation", "supervised", "yes (teacher)", "no", "teacher's samples", [&](uint64_t seed) {
                        evaluate::TeachParams tp;
                        tp.sim = eval.sim;
                        tp.seed = seed;
                        const auto t0 = Clock::now();
                        const auto samples = evaluate::Teach(tp).pairs;
                        // The robot listens standing still; the teacher's walking is not robot time.
                        return grown("onboard-estimation", learn::OnboardSet(samples, {}), learn::Fitness::kPercentPerClass, seed,
                                     static_cast<double>(samples.size()) * tp.sim.dt, t0);
                      }});
  const std::map<std::string, std::string> type = {{"reactive", "supervised (program)"},
                                                   {"principle-parts", "supervised (program)"},
                                                   {"sensor-prediction", "unsupervised"},
                                                   {"cluster-graph", "unsupervised"}};
  for (const std::string& name : learn::MemoryLearners())
    learners.push_back({name, type.at(name), "no", "no", "purposeful but random", [&, name](uint64_t seed) {
                          const auto memory = ctx.Memory(o.memory_seconds, seed);
                          const auto t0 = Clock::now();
                          learn::Fitness f;
                          const learn::TrainingSet set = learn::DefaultSet(name, memory, &f);
                          return grown(name, set, f, seed, o.memory_seconds, t0);
                        }});
  learners.push_back({"q-learning", "reinforcement", "no", "yes", "online trials", [&](uint64_t seed) {
                        learn::QLearnParams qp;
                        qp.sim = eval.sim;
                        qp.sim.collisions = false;
                        qp.seconds = o.q_seconds;
                        qp.seed = seed;
                        const auto t0 = Clock::now();
                        auto table = std::make_shared<const learn::QLearnResult>(learn::QLearnOnline(qp));
                        return Made{[&, table, qp] { return std::make_unique<learn::QPolicyController>(table->table, qp.states, qp, body); },
                                    table->experience_seconds, since(t0)};
                      }});

  std::vector<std::vector<std::string>> t = {{"learner", "learning", "human in loop", "physical repetition", "data",
                                              "robot-s used", "learn wall [s]", "followers holding", "runs held",
                                              "mean dist [m]", "max dist [m]", "max course diff [deg]", "osc/min"}};
  json rows = json::array();
  for (const auto& l : learners) {
    if (!o.only.empty() && std::find(o.only.begin(), o.only.end(), l.name) == o.only.end()) continue;
    std::vector<double> robot_s, wall, mean_d, max_d, max_cd, osc;
    int holding = 0, runs_held = 0, runs = 0;
    for (int k = 0; k < o.table_seeds; ++k) {
      const uint64_t seed = o.seed + static_cast<uint64_t>(k);
      const Made m = l.learn(seed);
      robot_s.push_back(m.robot_seconds);
      wall.push_back(m.wall);
      int held = 0;
      for (int e = 0; e < o.eval_seeds; ++e) {
        evaluate::EvaluationParams p = eval;
        p.seed = eval.seed + static_cast<uint64_t>(e);
        p.record = false;
        auto c = m.make();
        const auto r = evaluate::Evaluate(p, *c);
        ++runs;
        held += r.completed && r.lost_events == 0;
        mean_d.push_back(r.mean_distance);
        max_d.push_back(r.max_distance);
        max_cd.push_back(r.max_abs_course_diff);
        osc.push_back(r.turn_reversals_per_min);
      }
      runs_held += held;
      holding += held == o.eval_seeds;
    }
    const double worst = *std::max_element(max_d.begin(), max_d.end());
    t.push_back({l.name, l.type, l.human, l.physical, l.data, Fixed(Median(robot_s), 0), Fixed(Median(wall), 2),
                 std::to_string(holding) + "/" + std::to_string(o.table_seeds),
                 std::to_string(runs_held) + "/" + std::to_string(runs), Fixed(Median(mean_d), 2),
                 Fixed(Median(max_d), 2) + " (" + Fixed(worst, 1) + ")", Fixed(Median(max_cd), 1), Fixed(Median(osc), 1)});
    rows.push_back({{"learner", l.name}, {"learning", l.type}, {"human_in_loop", l.human}, {"physical_repetition", l.physical},
                    {"data", l.data}, {"robot_seconds_median", Median(robot_s)}, {"learn_wall_s_median", Median(wall)},
                    {"followers_holding", holding}, {"followers", o.table_seeds}, {"runs_held", runs_held}, {"runs", runs},
                    {"mean_distance_m_median", Median(mean_d)}, {"max_distance_m_median", Median(max_d)},
                    {"max_distance_m_worst", worst}, {"max_course_diff_deg_median", Median(max_cd)},
                    {"turn_reversals_per_min_median", Median(osc)}});
  }
  std::cout << "Table 7.1 of the seed, measured: per learner, " << o.table_seeds << " seeds (each its own memory of "
            << Fixed(o.memory_seconds, 0) << " s, teacher's samples, Q-learning run or GA run), each follower on the "
            << "two-lap course over " << o.eval_seeds << " evaluation seeds; \"followers holding\": held on every one "
            << "(completed, leader never lost); distances and course differences are medians over all runs (worst max "
            << "in brackets); osc/min = turn-command reversals within 5 deg of zero course difference\n";
  PrintTable(t);
  return rows;
}

int RunStudy(const StudyOpts& o) {
  auto at_least_one = [](int v, const char* flag) {
    if (v < 1) throw std::invalid_argument(std::string(flag) + " " + std::to_string(v) + ": expected >= 1");
  };
  at_least_one(o.seeds, "--seeds");
  at_least_one(o.table_seeds, "--table-seeds");
  at_least_one(o.eval_seeds, "--eval-seeds");
  if (o.budgets.empty() || o.q_budgets.empty() || o.ga_generations.empty())
    throw std::invalid_argument("--budgets, --q-budgets and --ga-generations: expected at least one value each");
  if (!(o.memory_seconds > 0) || !(o.q_seconds > 0))
    throw std::invalid_argument("--memory-seconds and --q-seconds: expected > 0");
  json report = {{"kind", "study"}, {"seed", o.seed}, {"created_utc", NowUtc()}};
  StudyContext ctx(o.threads);
  if (o.part == "all" || o.part == "table") report["table_7_1"] = RunTable(o, ctx);
  if (o.part == "all" || o.part == "efficiency") report.update(RunEfficiency(o, ctx));
  const std::string path = (std::filesystem::path(o.out) / "study.json").string();
  WriteJson(path, report);
  std::cout << "report: " << path << "\n";
  return 0;
}

}  // namespace

void AddQLearn(CLI::App& app, RunFn* run) {
  auto* cmd = app.add_subcommand("qlearn", "Q-learning comparator: learn a follower online in the simulator (§2.3.5)");
  struct Opts {
    learn::QLearnParams p;
    std::string out;
    double noise = -1;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--seconds", o->p.seconds, "Robot experience, s (default 100)");
  cmd->add_option("--alpha", o->p.alpha, "Learning rate (default 0.2)");
  cmd->add_option("--gamma", o->p.gamma, "Discount (default 0.9)");
  cmd->add_option("--epsilon", o->p.epsilon, "Exploration probability (default 0.1)");
  cmd->add_option("--decide-every", o->p.decide_every, "Ticks between decisions (default 5)");
  cmd->add_option("--seed", o->p.seed, "Seed");
  cmd->add_option("--noise", o->noise, "Relative sensor noise");
  cmd->add_option("-o,--out", o->out, "Q table file (text)")->required();
  cmd->callback([o, run, cmd] {
    const bool noise_given = cmd->count("--noise") > 0;
    *run = [o, noise_given] {
      learn::QLearnParams p = o->p;
      if (noise_given) p.sim.sensor_noise = o->noise;
      const auto t0 = std::chrono::steady_clock::now();
      const learn::QLearnResult r = learn::QLearnOnline(p);
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      WriteFileAtomic(o->out, learn::FormatQTable(r.table, p));
      std::cout << "Q-learning: " << Fixed(r.experience_seconds, 1) << " s of robot experience (" << r.steps << " steps, "
                << r.decisions << " decisions, " << r.restarts << " times carried back after losing the leader), "
                << Fixed(wall, 2) << " s wall; " << p.states.size() << " states x 3 actions\n"
                << "table: " << o->out << " (use as --controller qtable:" << o->out << ")\n";
      return 0;
    };
  });
}

void AddStudy(CLI::App& app, RunFn* run) {
  auto* cmd = app.add_subcommand("study", "Every learner side by side (Table 7.1 measured) and sample efficiency: robot-seconds each needs to match classic logic");
  auto o = std::make_shared<StudyOpts>();
  cmd->add_option("--part", o->part, "all, table (Table 7.1 measured) or efficiency (robot-seconds to match classic logic)")
      ->check(CLI::IsMember({"all", "table", "efficiency"}));
  cmd->add_option("--table-seeds", o->table_seeds, "table: memories (and GA, teacher, Q-learning runs) per learner (default 10)");
  cmd->add_option("--learners", o->only, "table: only these rows (names as in the table)")->delimiter(',');
  cmd->add_option("--eval-seeds", o->eval_seeds, "table: two-lap evaluations per follower (default 10)");
  cmd->add_option("--memory-seconds", o->memory_seconds, "table: length of each purposeful-but-random memory (default 100)");
  cmd->add_option("--q-seconds", o->q_seconds, "table: Q-learning's online experience (default 800)");
  cmd->add_option("--budgets", o->budgets, "Exploration seconds tried for the memory learners");
  cmd->add_option("--q-budgets", o->q_budgets, "Experience seconds at which Q-learning is judged");
  cmd->add_option("--ga-generations", o->ga_generations, "Generations at which the chapter-3 GA is judged");
  cmd->add_option("--seeds", o->seeds, "Evaluation seeds per judgement (default 5)");
  cmd->add_option("--seed", o->seed, "Seed of exploration, learning and Q-learning");
  cmd->add_option("--threads", o->threads, "GA threads (0 = all cores)");
  cmd->add_option("-o,--out", o->out, "Report folder");
  cmd->callback([o, run] { *run = [o] { return RunStudy(*o); }; });
}

}  // namespace shoal::cli
