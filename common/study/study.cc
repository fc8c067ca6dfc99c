#include "common/study/study.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <stdexcept>

#include "common/base/rng.h"
#include "common/base/stats.h"
#include "common/control/classic_logic.h"
#include "common/control/explorers.h"
#include "common/control/network_controller.h"
#include "common/evaluate/teach.h"
#include "common/learn/qlearning.h"
#include "common/memory/recent_memory.h"

namespace shoal::study {
namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

template <class F>
double MedianOf(const std::vector<evaluate::EvaluationResult>& runs, F field) {
  std::vector<double> v;
  v.reserve(runs.size());
  for (const auto& r : runs) v.push_back(field(r));
  return Median(v);
}

// Robot-seconds the chapter-3 GA would have spent had every trial run on the
// robot: evaluations x tests x expected steps (uniform in [min, max]).
double TrialSeconds(const train::TrainParams& p, const ga::GaResult& r) {
  return static_cast<double>(r.evaluations) * p.task.tests * 0.5 * (p.task.min_steps + p.task.max_steps) * p.task.sim.dt;
}

MakeController NetworkFollower(const StudySetup& s, std::shared_ptr<const nn::Network> net) {
  const control::BodyLimits body = s.body();
  const auto settings = s.settings.network;
  return [net, body, settings](uint64_t) { return std::make_unique<control::NetworkController>(net, body, settings); };
}

MakeController ClassicFollower(const StudySetup& s) {
  const control::BodyLimits body = s.body();
  const auto classic = s.settings.classic;
  return [body, classic](uint64_t) { return std::make_unique<control::ClassicLogicController>(classic, body); };
}

// A memory learner's follower grown with its defaults and GA seed `seed`;
// null when the memory gives this learner nothing to learn from.
std::shared_ptr<const nn::Network> GrowDefault(const learn::Learner& l, const learn::LearnInput& in, uint64_t seed,
                                               ThreadPool& pool, bool tolerate_unusable,
                                               const learn::LearnerParams& lp = {},
                                               std::optional<double> class_balance = {},
                                               std::optional<int> restarts = {}) {
  learn::BuiltSet built;
  try {
    built = learn::BuildSet(l, in, lp);
  } catch (const std::invalid_argument&) {
    if (tolerate_unusable) return nullptr;
    throw;
  }
  if (built.set.examples.empty()) {
    if (tolerate_unusable) return nullptr;
    learn::RequireExamples(in, built.set, built.hint);  // says what the learner would need
  }
  learn::GrowParams gp = l.grow;
  gp.ga.seed = seed;
  // The per-class fitness is the only one the balance changes.
  if (class_balance && gp.fitness == learn::Fitness::kPercentPerClass) gp.class_balance = *class_balance;
  if (restarts) gp.restarts = *restarts;
  return std::make_shared<const nn::Network>(learn::GrowNetwork(built.set, gp, pool).network);
}

// One row of Table 7.1: what the learner is, and how it makes a follower.
struct Made {
  MakeController make;
  double robot_seconds = 0, wall = 0;
};
struct RowMaker {
  std::string name, learning, human, physical, data;
  std::function<Made(uint64_t seed)> learn;
};

std::vector<RowMaker> RowMakers(const StudySetup& s, const TableParams& p, ThreadPool& pool) {
  std::vector<RowMaker> rows;
  rows.push_back({"classic logic", "none (hand-written)", "designer", "no", "-",
                  [&](uint64_t) { return Made{ClassicFollower(s), 0, 0}; }});
  rows.push_back({"chapter-3 GA", "unsupervised", "no", "yes", "physical trials", [&](uint64_t seed) {
                    train::TrainParams tp = s.train;
                    tp.ga.seed = seed;
                    const auto t0 = Clock::now();
                    const train::TrainResult r = train::GrowController(tp, pool);
                    auto net = std::make_shared<const nn::Network>(r.best);
                    return Made{NetworkFollower(s, net), TrialSeconds(tp, r.ga), Since(t0)};
                  }});
  for (const learn::Learner& l : learn::Learners()) {
    if (l.input == learn::LearnerInput::kSimModel) continue;  // the chapter-3 GA row above is its algorithm
    const bool teacher = l.input == learn::LearnerInput::kTeacherSamples;
    rows.push_back({l.name, l.learning, teacher ? "yes (teacher)" : "no", "no",
                    teacher ? "teacher's samples" : "purposeful but random", [&, teacher](uint64_t seed) {
                      std::vector<memory::SensorActionPair> pairs;
                      double robot_s = p.memory_seconds;
                      const auto t_teach = Clock::now();
                      if (teacher) {
                        evaluate::TeachParams tp;
                        tp.sim = s.eval.sim;
                        tp.seed = seed;
                        pairs = evaluate::Teach(tp).pairs;
                        // The robot listens standing still; the teacher's walking is not robot time.
                        robot_s = static_cast<double>(pairs.size()) * tp.sim.dt;
                      } else {
                        pairs = s.Memory(p.memory_seconds, seed);
                      }
                      // Learning time starts after exploring, but includes the teacher's sampling.
                      const auto t0 = teacher ? t_teach : Clock::now();
                      auto net = GrowDefault(l, {pairs, nullptr, l.name + ", seed " + std::to_string(seed)}, seed, pool,
                                             false, p.learner, p.class_balance, p.restarts);
                      return Made{NetworkFollower(s, net), robot_s, Since(t0)};
                    }});
  }
  rows.push_back({"q-learning", "reinforcement", "no", "yes", "online trials", [&](uint64_t seed) {
                    learn::QLearnParams qp;
                    qp.sim = s.eval.sim;
                    qp.sim.collisions = false;
                    qp.seconds = p.q_seconds;
                    qp.seed = seed;
                    const auto t0 = Clock::now();
                    auto table = std::make_shared<const learn::QLearnResult>(learn::QLearnOnline(qp));
                    const control::BodyLimits body = s.body();
                    return Made{[table, qp, body](uint64_t) {
                                  return std::make_unique<learn::QPolicyController>(table->table, qp.states, qp, body);
                                },
                                table->experience_seconds, Since(t0)};
                  }});
  return rows;
}

// Throws std::invalid_argument for a name in `only` that is no row.
void CheckRows(const std::vector<std::string>& names, const std::vector<std::string>& only) {
  for (const auto& n : only)
    if (std::find(names.begin(), names.end(), n) == names.end())
      throw std::invalid_argument("row '" + n + "': expected " + learn::JoinNames(names));
}

}  // namespace

bool SeedRuns::held_all() const { return completed == static_cast<int>(runs.size()) && lost == 0; }
double SeedRuns::mean_distance() const { return MedianOf(runs, [](const auto& r) { return r.mean_distance; }); }
double SeedRuns::max_distance() const { return MedianOf(runs, [](const auto& r) { return r.max_distance; }); }
double SeedRuns::course_diff() const { return MedianOf(runs, [](const auto& r) { return r.mean_abs_course_diff; }); }
double SeedRuns::turn_reversals_per_min() const {
  return MedianOf(runs, [](const auto& r) { return r.turn_reversals_per_min; });
}
double SeedRuns::slope_reversals_per_min() const {
  return MedianOf(runs, [](const auto& r) { return r.slope_reversals_per_min; });
}
double SeedRuns::duration() const { return MedianOf(runs, [](const auto& r) { return r.duration; }); }
std::optional<double> SeedRuns::realign() const {
  std::vector<double> v;
  for (const auto& r : runs)
    if (static_cast<int>(r.turns.size()) > r.turns_not_realigned) v.push_back(r.mean_realign);
  if (v.empty()) return std::nullopt;
  return Median(v);
}

SeedRuns EvaluateSeeds(const evaluate::EvaluationParams& base, int seeds, const MakeController& make,
                       bool record_first) {
  if (seeds < 1) throw std::invalid_argument("seeds = " + std::to_string(seeds) + ": expected >= 1");
  SeedRuns s;
  for (int k = 0; k < seeds; ++k) {
    evaluate::EvaluationParams p = base;
    p.seed = base.seed + static_cast<uint64_t>(k);
    p.record = record_first && k == 0;
    auto c = make(p.seed);
    s.runs.push_back(evaluate::Evaluate(p, *c));
    const auto& r = s.runs.back();
    s.completed += r.completed;
    s.lost += r.lost_events;
    s.not_realigned += r.turns_not_realigned;
  }
  return s;
}

control::BodyLimits StudySetup::body() const { return control::BodyLimits::From(eval.sim); }

std::vector<memory::SensorActionPair> StudySetup::Memory(double seconds, uint64_t seed) const {
  evaluate::ExploreParams ep;
  ep.sim = eval.sim;
  ep.sim.collisions = false;
  ep.seconds = seconds;
  ep.seed = seed;
  control::PurposefulRandomExplorer explorer(settings.explorer, body(), Rng::Derive(seed, 0x6578706cULL, 1));
  return evaluate::Explore(ep, explorer).pairs;
}

Judged Judge(const evaluate::EvaluationParams& base, int seeds, const MakeController& make, const Reference& ref) {
  const SeedRuns s = EvaluateSeeds(base, seeds, make);
  Judged j;
  j.completed = s.completed;
  j.lost = s.lost;
  j.not_realigned = s.not_realigned;
  j.mean_distance = s.mean_distance();
  j.course_diff = s.course_diff();
  j.ok = j.completed == seeds && j.lost == 0 && j.not_realigned == 0 &&
         (ref.distance <= 0 || (j.mean_distance <= 1.1 * ref.distance && j.course_diff <= 1.5 * ref.course_diff));
  return j;
}

std::vector<std::string> Table71Rows() {
  std::vector<std::string> names = {"classic logic", "chapter-3 GA"};
  for (const learn::Learner& l : learn::Learners())
    if (l.input != learn::LearnerInput::kSimModel) names.push_back(l.name);
  names.push_back("q-learning");
  return names;
}

void TableParams::Validate() const {
  if (table_seeds < 1) throw std::invalid_argument("table_seeds = " + std::to_string(table_seeds) + ": expected >= 1");
  if (eval_seeds < 1) throw std::invalid_argument("eval_seeds = " + std::to_string(eval_seeds) + ": expected >= 1");
  if (!(memory_seconds > 0)) throw std::invalid_argument("memory_seconds = " + std::to_string(memory_seconds) + ": expected > 0");
  if (!(q_seconds > 0)) throw std::invalid_argument("q_seconds = " + std::to_string(q_seconds) + ": expected > 0");
}

void EfficiencyParams::Validate() const {
  if (seeds < 1) throw std::invalid_argument("seeds = " + std::to_string(seeds) + ": expected >= 1");
  if (budgets.empty() || q_budgets.empty() || ga_generations.empty())
    throw std::invalid_argument("budgets, q_budgets, ga_generations: expected at least one value each");
}

std::vector<TableRow> Table71(const StudySetup& setup, const TableParams& p, ThreadPool& pool) {
  p.Validate();
  const std::vector<std::string> names = Table71Rows();
  CheckRows(names, p.only);
  std::vector<TableRow> rows;
  for (const RowMaker& m : RowMakers(setup, p, pool)) {
    if (!p.only.empty() && std::find(p.only.begin(), p.only.end(), m.name) == p.only.end()) continue;
    TableRow row;
    row.learner = m.name, row.learning = m.learning, row.human = m.human, row.physical = m.physical, row.data = m.data;
    row.followers = p.table_seeds;
    for (int k = 0; k < p.table_seeds; ++k) {
      const Made made = m.learn(p.seed + static_cast<uint64_t>(k));
      row.robot_seconds.push_back(made.robot_seconds);
      row.learn_wall.push_back(made.wall);
      const SeedRuns s = EvaluateSeeds(setup.eval, p.eval_seeds, made.make);
      int held = 0;
      for (const auto& r : s.runs) {
        held += r.completed && r.lost_events == 0;
        row.mean_distance.push_back(r.mean_distance);
        row.max_distance.push_back(r.max_distance);
        row.max_course_diff.push_back(r.max_abs_course_diff);
        row.turn_reversals_per_min.push_back(r.turn_reversals_per_min);
      }
      row.runs += p.eval_seeds;
      row.runs_held += held;
      row.followers_holding += held == p.eval_seeds;
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

std::optional<size_t> EfficiencyRow::passed_at() const {
  for (size_t i = 0; i < curve.size(); ++i)
    if (curve[i].judged.ok) return i;
  return std::nullopt;
}

Efficiency SampleEfficiency(const StudySetup& s, const EfficiencyParams& p, ThreadPool& pool) {
  p.Validate();
  Efficiency e;
  const Judged classic = Judge(s.eval, p.seeds, ClassicFollower(s), {});
  e.reference = {classic.mean_distance, classic.course_diff};

  // Memory learners: explore T s with purposeful-but-random, learn, judge.
  std::map<std::string, EfficiencyRow> by_name;
  for (double t : p.budgets) {
    const auto memory = s.Memory(t, p.seed);
    for (const learn::Learner& l : learn::Learners()) {
      if (l.input != learn::LearnerInput::kMemory) continue;
      EfficiencyRow& row = by_name[l.name];
      row.learner = l.name;
      const auto t0 = Clock::now();
      auto net = GrowDefault(l, {memory}, p.seed, pool, true);
      if (!net) {
        row.curve.push_back({t, Judged{}});  // too little memory for this learner
        continue;
      }
      row.learn_wall += Since(t0);
      row.curve.push_back({t, Judge(s.eval, p.seeds, NetworkFollower(s, net), e.reference)});
    }
  }
  for (auto& [name, row] : by_name) e.rows.push_back(std::move(row));

  // Q-learning: online, every step physical; judged as it passes each budget.
  {
    learn::QLearnParams qp;
    qp.sim = s.eval.sim;
    qp.sim.collisions = false;
    qp.seconds = p.q_budgets.back();
    qp.seed = p.seed;
    EfficiencyRow row;
    row.learner = "q-learning";
    size_t next = 0;
    const auto t0 = Clock::now();
    double judge_wall = 0;
    const control::BodyLimits body = s.body();
    learn::QLearnOnline(qp, [&](const learn::QTable& table, double seconds) {
      if (next >= p.q_budgets.size() || seconds + 1e-9 < p.q_budgets[next]) return;
      ++next;
      const auto j0 = Clock::now();
      row.curve.push_back({seconds, Judge(s.eval, p.seeds, [&](uint64_t) {
                             return std::make_unique<learn::QPolicyController>(table, qp.states, qp, body);
                           }, e.reference)});
      judge_wall += Since(j0);
    }, p.q_budgets.front() > 10 ? 10 : p.q_budgets.front());
    row.learn_wall = Since(t0) - judge_wall;
    e.rows.push_back(std::move(row));
  }

  // The chapter-3 GA: every fitness test is a trial run, counted as if physical.
  {
    EfficiencyRow row;
    row.learner = "chapter-3 GA (trials)";
    for (int g : p.ga_generations) {
      train::TrainParams tp = s.train;
      tp.ga.generations = g;
      tp.ga.stall_generations = 0;
      tp.ga.seed = p.seed;
      const auto t0 = Clock::now();
      const train::TrainResult r = train::GrowController(tp, pool);
      row.learn_wall += Since(t0);
      auto net = std::make_shared<const nn::Network>(r.best);
      row.curve.push_back({TrialSeconds(tp, r.ga), Judge(s.eval, p.seeds, NetworkFollower(s, net), e.reference)});
    }
    e.rows.push_back(std::move(row));
  }
  return e;
}

sim::SimParams Condition::Apply(sim::SimParams b) const {
  b.sensor_noise = sensor_noise;
  b.left_gain = left_gain;
  b.sensor_offset = sensor_offset;
  b.ambient_volume *= loudness;
  b.speed_volume_gain *= loudness;
  return b;
}

std::vector<Condition> RobustnessConditions() {
  auto named = [](std::string name) {
    Condition c;
    c.name = std::move(name);
    return c;
  };
  std::vector<Condition> v = {named("noise 2%")};
  for (int pct : {0, 4, 6}) {
    v.push_back(named("noise " + std::to_string(pct) + "%"));
    v.back().sensor_noise = pct / 100.0;
  }
  for (int tenths : {8, 7, 6}) {
    v.push_back(named("left gain 0." + std::to_string(tenths)));
    v.back().left_gain = tenths / 10.0;
  }
  v.push_back(named("ears 0.25 m"));
  v.back().sensor_offset = 0.25;
  v.push_back(named("ears 1 m"));
  v.back().sensor_offset = 1.0;
  v.push_back(named("4x louder"));
  v.back().loudness = 4;
  return v;
}

std::vector<std::string> RobustnessCourses() {
  return {"two_lap", "zigzag_gentle", "zigzag_sharp", "figure_eight", "straight_speeds", "tight_loop", "wide_loop"};
}
std::vector<std::string> AsideCourses() { return {"aside_hairpins", "aside_pentagon"}; }

void RobustnessParams::Validate() const {
  if (conditions.empty()) throw std::invalid_argument("conditions: expected at least one");
  if (courses.empty()) throw std::invalid_argument("courses: expected at least one");
  if (aside.size() != courses.size())
    throw std::invalid_argument("aside: " + std::to_string(aside.size()) + " flags for " +
                                std::to_string(courses.size()) + " courses");
  for (const auto& c : conditions) {
    if (!(c.loudness > 0)) throw std::invalid_argument("condition '" + c.name + "': loudness expected > 0");
    try {
      c.Apply({}).Validate();
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("condition '" + c.name + "': " + e.what());
    }
  }
  for (const auto& c : courses) c.Validate();
  if (memories < 1) throw std::invalid_argument("memories = " + std::to_string(memories) + ": expected >= 1");
  if (seed < 1) throw std::invalid_argument("seed = 0: expected >= 1 (the first memory's seed)");
  if (eval_seeds < 1) throw std::invalid_argument("eval_seeds = " + std::to_string(eval_seeds) + ": expected >= 1");
  if (!(memory_seconds > 0)) throw std::invalid_argument("memory_seconds: expected > 0");
  if (!(q_seconds > 0)) throw std::invalid_argument("q_seconds: expected > 0");
}

Robustness RobustnessStudy(const StudySetup& setup, const RobustnessParams& p, ThreadPool& pool) {
  p.Validate();
  const std::vector<std::string> names = Table71Rows();
  CheckRows(names, p.only);
  auto wanted = [&](const std::string& n) { return p.only.empty() || std::find(p.only.begin(), p.only.end(), n) != p.only.end(); };
  Robustness out;
  for (const auto& c : p.conditions) out.conditions.push_back(c.name);
  for (const auto& c : p.courses) out.courses.push_back(c.name);
  out.aside = p.aside;
  for (const auto& n : names)
    if (wanted(n)) {
      out.rows.emplace_back();
      out.rows.back().learner = n;
      out.rows.back().cells.assign(p.conditions.size(), std::vector<RobustnessCell>(p.courses.size()));
    }
  TableParams tp;
  tp.memory_seconds = p.memory_seconds;
  tp.q_seconds = p.q_seconds;
  tp.learner = p.learner;
  tp.class_balance = p.class_balance;
  tp.restarts = p.restarts;
  for (size_t ci = 0; ci < p.conditions.size(); ++ci) {
    const Condition& cond = p.conditions[ci];
    StudySetup s = setup;
    s.eval.sim = cond.Apply(setup.eval.sim);
    s.train.task.sim = cond.Apply(setup.train.task.sim);
    size_t ri = 0;
    for (const RowMaker& m : RowMakers(s, tp, pool)) {
      if (!wanted(m.name)) continue;
      RobustnessRow& row = out.rows[ri++];
      for (int k = 0; k < p.memories; ++k) {
        const uint64_t seed = p.seed + static_cast<uint64_t>(k);
        Made made;
        try {
          made = m.learn(seed);
        } catch (const std::exception& e) {
          // A memory that gives no follower counts as a follower that never held.
          row.failures.push_back(cond.name + ", seed " + std::to_string(seed) + ": " + e.what());
          for (auto& cell : row.cells[ci]) ++cell.followers;
          continue;
        }
        row.learn_wall.push_back(made.wall);
        for (size_t j = 0; j < p.courses.size(); ++j) {
          evaluate::EvaluationParams e = s.eval;
          e.course = p.courses[j];
          // Each follower gets its own noise, drawn from its own seed: ten copies
          // of classic logic are ten runs, not one, and seeds set aside are new runs too.
          e.seed = s.eval.seed + (seed - 1) * static_cast<uint64_t>(p.eval_seeds);
          const SeedRuns runs = EvaluateSeeds(e, p.eval_seeds, made.make);
          RobustnessCell& cell = row.cells[ci][j];
          ++cell.followers;
          cell.held += runs.held_all();
          cell.lost_events += runs.lost;
          for (const auto& r : runs.runs) {
            cell.turn_reversals_per_min.push_back(r.turn_reversals_per_min);
            cell.mean_distance.push_back(r.mean_distance);
          }
        }
      }
    }
  }
  return out;
}

std::vector<AmbiguityRow> AmbiguityStudy(const AmbiguityStudyInputs& in, const AmbiguityStudyParams& p,
                                         ThreadPool& pool) {
  if (p.first > p.last)
    throw std::invalid_argument("seeds " + std::to_string(p.first) + "-" + std::to_string(p.last) +
                                ": expected the first <= the last");
  if (p.eval_seeds < 1) throw std::invalid_argument("eval_seeds: expected >= 1");
  std::vector<const learn::Learner*> learners;
  for (const auto& name : p.learners) {
    const learn::Learner& l = learn::FindLearner(name);
    if (l.input != learn::LearnerInput::kMemory)
      throw std::invalid_argument("learner '" + name + "': expected a learner of memories (" +
                                  learn::JoinNames(learn::LearnerNames(learn::LearnerInput::kMemory)) + ")");
    l.validate(p.learner);
    learners.push_back(&l);
  }
  std::vector<AmbiguityRow> rows;
  for (const auto* l : learners) {
    rows.emplace_back();
    rows.back().learner = l->name;
  }
  const control::BodyLimits explore_body = control::BodyLimits::From(in.explore.sim);
  const control::BodyLimits ambiguity_body = control::BodyLimits::From(in.ambiguity.sim);
  const control::BodyLimits eval_body = control::BodyLimits::From(in.eval.sim);
  for (uint64_t seed = p.first; seed <= p.last; ++seed) {
    evaluate::ExploreParams ep = in.explore;
    ep.seed = seed;
    control::PurposefulRandomExplorer explorer(in.explore_settings.explorer, explore_body,
                                               Rng::Derive(seed, 0x6578706cULL, 1));
    const auto memory = evaluate::Explore(ep, explorer).pairs;
    for (size_t i = 0; i < learners.size(); ++i) {
      AmbiguityRow& row = rows[i];
      ++row.memories;
      learn::GrowParams gp = learners[i]->grow;
      if (p.population) gp.ga.population = *p.population;
      if (p.stall) gp.ga.stall_generations = *p.stall;
      gp.ga.seed = p.seed;
      learn::LearnerParams lp = p.learner;
      lp.sensor_prediction.seed = p.seed;  // as shoal learn: the GA's seed
      std::shared_ptr<const nn::Network> net;
      try {
        net = std::make_shared<const nn::Network>(
            learn::LearnFollower(*learners[i], {memory, nullptr, "seed " + std::to_string(seed)}, lp, gp, pool)
                .grown.network);
      } catch (const std::exception& e) {
        row.failures.push_back(e.what());
        continue;
      }
      const auto results = evaluate::RunAmbiguity(in.ambiguity, [&] {
        return std::make_unique<control::NetworkController>(net, ambiguity_body, in.ambiguity_settings.network);
      });
      for (const auto& r : results) {
        const bool fast = r.speed > 1;
        (fast ? row.fast_symmetric : row.slow_symmetric) += r.symmetric;
        (fast ? row.fast_resolved : row.slow_resolved) += r.resolved();
      }
      const SeedRuns two_lap = EvaluateSeeds(in.eval, p.eval_seeds, [&](uint64_t) {
        return std::make_unique<control::NetworkController>(net, eval_body, in.eval_settings.network);
      });
      row.two_lap_held += two_lap.held_all();
      row.course_diff.push_back(two_lap.course_diff());
    }
  }
  return rows;
}

namespace {

// Passes every reading to `inner` and keeps what was heard and done, as a robot's memory does.
class Recording : public control::Controller {
 public:
  Recording(control::Controller& inner, double dt, double straight_band)
      : inner_(inner), dt_(dt), straight_band_(straight_band) {}
  sim::Action Act(const sim::SensorReading& r) override {
    const sim::Action a = inner_.Act(r);
    pairs.push_back({.left = r.left,
                     .intensity = 0.5 * (r.left + r.right),
                     .right = r.right,
                     .action = memory::DiscreteAction(a.turn, straight_band_),
                     .turn = a.turn,
                     .speed = a.speed,
                     .tick = pairs.size(),
                     .time = static_cast<double>(pairs.size()) * dt_});
    return a;
  }
  void Reset() override { inner_.Reset(); }
  std::string name() const override { return inner_.name(); }
  std::vector<memory::SensorActionPair> pairs;

 private:
  control::Controller& inner_;
  double dt_, straight_band_;
};

std::vector<double> Ranks(const std::vector<double>& v) {
  std::vector<size_t> order(v.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return v[a] < v[b]; });
  std::vector<double> rank(v.size());
  for (size_t i = 0; i < order.size();) {
    size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    for (size_t k = i; k <= j; ++k) rank[order[k]] = 0.5 * static_cast<double>(i + j);
    i = j + 1;
  }
  return rank;
}

}  // namespace

double Spearman(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size() || a.size() < 2)
    throw std::invalid_argument("Spearman: expected two lists of one length >= 2, got " + std::to_string(a.size()) +
                                " and " + std::to_string(b.size()));
  const std::vector<double> ra = Ranks(a), rb = Ranks(b);
  const double n = static_cast<double>(a.size()), mean = 0.5 * (n - 1);
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < ra.size(); ++i) {
    sab += (ra[i] - mean) * (rb[i] - mean);
    saa += (ra[i] - mean) * (ra[i] - mean);
    sbb += (rb[i] - mean) * (rb[i] - mean);
  }
  return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : 0.0;
}

void ModelRankParams::Validate() const {
  auto gain = [](double g, const char* field) {
    if (!(g > 0 && g <= 10)) throw std::invalid_argument(std::string(field) + " = " + std::to_string(g) + ": expected 0 < gain <= 10");
  };
  gain(left_gain, "left_gain");
  gain(right_gain, "right_gain");
  for (double g : candidate_gains) gain(g, "candidate_gains");
  if (std::find(candidate_gains.begin(), candidate_gains.end(), 1.0) == candidate_gains.end())
    throw std::invalid_argument("candidate_gains: expected 1 among them (the robot's controller before the fault)");
  if (candidates_per_gain < 1) throw std::invalid_argument("candidates_per_gain: expected >= 1");
  if (candidate_gains.size() * static_cast<size_t>(candidates_per_gain) < 3)
    throw std::invalid_argument("candidate_gains x candidates_per_gain: expected >= 3 candidates to rank");
  if (generations < 1) throw std::invalid_argument("generations: expected >= 1");
  if (eval_seeds < 1) throw std::invalid_argument("eval_seeds: expected >= 1");
  if (model_tests < 1) throw std::invalid_argument("model_tests: expected >= 1");
  if (!(memory_seconds >= 10 && memory_seconds <= 3600)) throw std::invalid_argument("memory_seconds: expected 10..3600");
}

ModelRank RankModels(const StudySetup& setup, const ModelRankParams& p, ThreadPool& pool) {
  p.Validate();
  ModelRank out;
  std::vector<std::shared_ptr<const nn::Network>> nets;
  for (double g : p.candidate_gains)
    for (int j = 0; j < p.candidates_per_gain; ++j) {
      train::TrainParams tp = setup.train;
      tp.task.sim.left_gain = g;
      tp.ga.generations = p.generations;
      tp.ga.seed = p.seed + static_cast<uint64_t>(j);
      nets.push_back(std::make_shared<const nn::Network>(train::GrowController(tp, pool).best));
      out.candidates.push_back({.grown_for = g, .seed = tp.ga.seed});
    }
  // The robot's memory, with its true ears.
  evaluate::EvaluationParams robot = setup.eval;
  robot.sim.left_gain = p.left_gain;
  robot.sim.right_gain = p.right_gain;
  std::vector<memory::SensorActionPair> memory;
  if (p.explore) {
    StudySetup fouled = setup;
    fouled.eval.sim = robot.sim;
    memory = fouled.Memory(p.memory_seconds, p.seed);
  } else {
    size_t before = 0;
    while (out.candidates[before].grown_for != 1.0) ++before;
    control::NetworkController controller(nets[before], setup.body(), setup.settings.network);
    Recording rec(controller, robot.sim.dt, 0.25 * setup.body().max_turn_per_step);
    evaluate::EvaluationParams e = robot;
    e.record = false;
    e.max_duration = p.memory_seconds;
    e.seed = p.seed;
    evaluate::Evaluate(e, rec);
    memory = std::move(rec.pairs);
  }
  out.prior.top_speed = setup.train.task.sim.top_speed;
  out.prior.sensor_noise = setup.train.task.sim.sensor_noise;
  out.fitted = learn::FitRobotModel(memory, out.prior);
  auto on_model = [&](const learn::RobotModel& m, const nn::Network& net) {
    train::TaskParams tp = setup.train.task;
    tp.sim.left_gain = m.left_gain;
    tp.sim.right_gain = m.right_gain;
    tp.sim.sensor_noise = m.sensor_noise;
    tp.sim.top_speed = m.top_speed;
    tp.tests = p.model_tests;
    Rng rng = Rng::Derive(p.seed, 0x72616e6bULL);  // the same tests for every candidate
    return train::EvaluateNetwork(net, tp, rng);
  };
  std::vector<double> robot_s, prior_s, fitted_s;
  for (size_t i = 0; i < nets.size(); ++i) {
    RankedCandidate& c = out.candidates[i];
    const SeedRuns runs = EvaluateSeeds(robot, p.eval_seeds, NetworkFollower(setup, nets[i]));
    c.robot = runs.mean_distance();
    c.robot_lost = runs.lost;
    c.prior = on_model(out.prior, *nets[i]);
    c.fitted = on_model(out.fitted, *nets[i]);
    robot_s.push_back(c.robot);
    prior_s.push_back(c.prior);
    fitted_s.push_back(c.fitted);
  }
  out.rho_prior = Spearman(robot_s, prior_s);
  out.rho_fitted = Spearman(robot_s, fitted_s);
  auto robot_of_best = [&](const std::vector<double>& model) {
    return robot_s[static_cast<size_t>(std::min_element(model.begin(), model.end()) - model.begin())];
  };
  out.robot_of_prior_best = robot_of_best(prior_s);
  out.robot_of_fitted_best = robot_of_best(fitted_s);
  out.robot_best = *std::min_element(robot_s.begin(), robot_s.end());
  return out;
}

}  // namespace shoal::study
