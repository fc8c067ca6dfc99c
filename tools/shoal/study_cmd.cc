// shoal qlearn: the Q-learning comparator, learning online in the simulator.
// shoal study: the protocols of common/study/study.h on the built-in
//   scenario — Table 7.1 of the dissertation measured, sample efficiency,
//   the front/back ambiguity of learned followers, and every learner off the
//   training course (robustness) — rendered as tables
//   and study.json.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <regex>

#include "common/base/atomic_file.h"
#include "common/base/parallel.h"
#include "common/learn/qlearning.h"
#include "common/study/study.h"
#include "tools/shoal/commands.h"
#include "tools/shoal/learner_flags.h"
#include "tools/shoal/report.h"

namespace shoal::cli {
namespace {

using nlohmann::json;

struct StudyOpts {
  std::string out = "reports/study";
  std::string part = "all";
  study::TableParams table;
  study::EfficiencyParams efficiency;
  std::string ambiguity_seeds = "1-10", source = "stationary";
  std::vector<std::string> learners;  // table: rows; ambiguity: learners
  LearnerFlags learner;
  int population = 0, stall = 0;  // ambiguity: when given
  double balance = 0;             // robustness: when given
  int restarts = 1;
  study::ModelRankParams model;
  std::vector<double> ears = {0.5, 1.0};
  study::RobustnessParams robust;
  std::vector<std::string> courses, conditions;
  bool aside = false, no_plot = false;
  std::string set;  // scenario overrides
  std::set<std::string> given;
  int threads = 0;
};

study::StudySetup Setup(const std::string& overrides) {
  LoadedScenario s = LoadScenario("");
  // The studies' chapter-3 GA is the dissertation's learner, scored by
  // distance alone: the demo grows its formation follower with a distance
  // band, which would change Table 7.1's row. --set can put one back.
  s.msg.mutable_train()->clear_keep_distance_m();
  ApplyOverrides(overrides, &s);
  const config::Source esrc = s.source->Nested(s.msg, "evaluate");
  study::StudySetup setup;
  setup.eval = config::ToEvaluationParams(s.msg.evaluate(), esrc);
  setup.settings = config::ToControllerSettings(s.msg.evaluate().controller(), esrc);
  setup.train = config::ToTrainParams(s.msg.train(), s.source->Nested(s.msg, "train"));
  return setup;
}

json CurveJson(const study::EfficiencyRow& row) {
  json pts = json::array();
  for (const auto& [t, j] : row.curve)
    pts.push_back({{"robot_seconds", t}, {"passed", j.ok}, {"completed", j.completed}, {"lost", j.lost},
                   {"turns_not_realigned", j.not_realigned}, {"mean_distance_m", j.mean_distance},
                   {"mean_abs_course_diff_deg", j.course_diff}});
  return pts;
}

json RenderEfficiency(const study::Efficiency& e, int seeds) {
  const auto& ref = e.reference;
  std::cout << "reference: classic logic, median mean distance " << Fixed(ref.distance, 3) << " m, mean |course diff| "
            << Fixed(ref.course_diff, 2) << " deg over " << seeds
            << " seeds; a follower passes when it completes every seed without losing the leader, re-aligns after every "
               "turn, within " << Fixed(1.1 * ref.distance, 3) << " m and " << Fixed(1.5 * ref.course_diff, 2) << " deg\n";
  json rows = json::array();
  std::vector<std::vector<std::string>> table = {{"learner", "robot-seconds tried", "passed at [robot-s]", "mean dist there [m]", "learning wall, all budgets [s]"}};
  for (const auto& row : e.rows) {
    std::string tried;
    for (const auto& [t, j] : row.curve) tried += (tried.empty() ? "" : " ") + Fixed(t, 0) + (j.ok ? "+" : "-");
    const auto at = row.passed_at();
    const double first = at ? row.curve[*at].robot_seconds : -1;
    rows.push_back({{"learner", row.learner}, {"passed_at_robot_seconds", at ? json(first) : json(nullptr)},
                    {"curve", CurveJson(row)}, {"learning_wall_s", row.learn_wall}});
    table.push_back({row.learner, tried, at ? Fixed(first, 0) : "not within the budgets",
                     at ? Fixed(row.curve[*at].judged.mean_distance, 3) : "-", Fixed(row.learn_wall, 2)});
  }
  std::cout << "\nSample efficiency: robot-seconds of experience until a follower matches classic logic\n";
  PrintTable(table);
  std::cout << "(+ passed, - not; memory learners: seconds of purposeful exploration; Q-learning: seconds of online "
               "experience; GA: evaluations x tests x expected steps, as if every trial ran on the robot)\n";
  return {{"reference_mean_distance_m", ref.distance}, {"reference_course_diff_deg", ref.course_diff},
          {"seeds", seeds}, {"learners", rows}};
}

json RenderTable(const std::vector<study::TableRow>& rows, const study::TableParams& p) {
  std::vector<std::vector<std::string>> t = {{"learner", "learning", "human in loop", "physical repetition", "data",
                                              "robot-s used", "learn wall [s]", "followers holding", "runs held",
                                              "mean dist [m]", "max dist [m]", "max course diff [deg]", "osc/min"}};
  json out = json::array();
  for (const auto& r : rows) {
    const double worst = *std::max_element(r.max_distance.begin(), r.max_distance.end());
    t.push_back({r.learner, r.learning, r.human, r.physical, r.data, Fixed(Median(r.robot_seconds), 0),
                 Fixed(Median(r.learn_wall), 2), std::to_string(r.followers_holding) + "/" + std::to_string(r.followers),
                 std::to_string(r.runs_held) + "/" + std::to_string(r.runs), Fixed(Median(r.mean_distance), 2),
                 Fixed(Median(r.max_distance), 2) + " (" + Fixed(worst, 1) + ")", Fixed(Median(r.max_course_diff), 1),
                 Fixed(Median(r.turn_reversals_per_min), 1)});
    out.push_back({{"learner", r.learner}, {"learning", r.learning}, {"human_in_loop", r.human},
                   {"physical_repetition", r.physical}, {"data", r.data},
                   {"robot_seconds_median", Median(r.robot_seconds)}, {"learn_wall_s_median", Median(r.learn_wall)},
                   {"followers_holding", r.followers_holding}, {"followers", r.followers}, {"runs_held", r.runs_held},
                   {"runs", r.runs}, {"mean_distance_m_median", Median(r.mean_distance)},
                   {"max_distance_m_median", Median(r.max_distance)}, {"max_distance_m_worst", worst},
                   {"max_course_diff_deg_median", Median(r.max_course_diff)},
                   {"turn_reversals_per_min_median", Median(r.turn_reversals_per_min)}});
  }
  std::cout << "Table 7.1 of the dissertation, measured: per learner, " << p.table_seeds << " seeds (each its own memory of "
            << Fixed(p.memory_seconds, 0) << " s, teacher's samples, Q-learning run or GA run), each follower on the "
            << "two-lap course over " << p.eval_seeds << " evaluation seeds; \"followers holding\": held on every one "
            << "(completed, leader never lost); distances and course differences are medians over all runs (worst max "
            << "in brackets); osc/min = turn-command reversals within 5 deg of zero course difference\n";
  PrintTable(t);
  return out;
}

// The ambiguity study's inputs from the built-in scenario, as shoal explore,
// shoal evaluate --ambiguity and shoal evaluate read them.
study::AmbiguityStudyInputs AmbiguityInputs(const std::string& source, const std::string& overrides) {
  LoadedScenario s = LoadScenario("");
  ApplyOverrides(overrides, &s);
  ApplyOverrides(std::string("explore { source: ") + (source == "passing" ? "PASSING" : "STATIONARY") + " }", &s);
  study::AmbiguityStudyInputs in;
  const config::Source xsrc = s.source->Nested(s.msg, "explore");
  in.explore = config::ToExploreParams(s.msg.explore(), xsrc);
  in.explore_settings = config::ToControllerSettings(s.msg.explore().controller(), xsrc.Nested(s.msg.explore(), "controller"));
  const config::Source asrc = s.source->Nested(s.msg, "ambiguity");
  in.ambiguity = config::ToAmbiguityParams(s.msg.ambiguity(), asrc);
  in.ambiguity_settings = config::ToControllerSettings(s.msg.ambiguity().controller(), asrc.Nested(s.msg.ambiguity(), "controller"));
  const config::Source esrc = s.source->Nested(s.msg, "evaluate");
  in.eval = config::ToEvaluationParams(s.msg.evaluate(), esrc);
  in.eval_settings = config::ToControllerSettings(s.msg.evaluate().controller(), esrc.Nested(s.msg.evaluate(), "controller"));
  return in;
}

json RenderAmbiguity(const std::vector<study::AmbiguityRow>& rows, const study::AmbiguityStudyParams& p) {
  const uint64_t n = p.last - p.first + 1;
  std::cout << "front/back ambiguity, memories of seeds " << p.first << "-" << p.last << ": symmetric passes / resolved, of "
            << n << "; two-lap on " << p.eval_seeds << " seeds\n";
  std::vector<std::vector<std::string>> t = {{"learner", "fast 1.5 m/s", "slow 0.2 m/s", "two-lap held", "median mean |course diff|"}};
  json out = json::array();
  for (const auto& r : rows) {
    t.push_back({r.learner, std::to_string(r.fast_symmetric) + " / " + std::to_string(r.fast_resolved),
                 std::to_string(r.slow_symmetric) + " / " + std::to_string(r.slow_resolved),
                 std::to_string(r.two_lap_held) + " / " + std::to_string(n), Fixed(Median(r.course_diff), 1) + " deg"});
    out.push_back({{"learner", r.learner}, {"memories", r.memories}, {"fast_symmetric", r.fast_symmetric},
                   {"fast_resolved", r.fast_resolved}, {"slow_symmetric", r.slow_symmetric},
                   {"slow_resolved", r.slow_resolved}, {"two_lap_held", r.two_lap_held},
                   {"course_diff_deg", r.course_diff}, {"failures", r.failures}});
    for (const auto& f : r.failures) std::cerr << "shoal: warning: " << r.learner << ": " << f << "\n";
  }
  PrintTable(t);
  return out;
}

study::AmbiguityStudyParams AmbiguityParams(const StudyOpts& o) {
  study::AmbiguityStudyParams p;
  const std::string& s = o.ambiguity_seeds;
  const std::invalid_argument bad("--ambiguity-seeds " + s + ": expected A-B with A <= B");
  std::smatch m;
  if (!std::regex_match(s, m, std::regex("([0-9]{1,9})(?:-([0-9]{1,9}))?"))) throw bad;
  p.first = std::stoull(m[1]);
  p.last = m[2].matched ? std::stoull(m[2]) : p.first;
  if (p.first > p.last) throw bad;
  if (!o.learners.empty()) p.learners = o.learners;
  p.learner = o.learner.Params();
  p.seed = o.table.seed;
  if (o.given.count("--population")) {
    if (o.population < 2) throw std::invalid_argument("--population " + std::to_string(o.population) + ": expected >= 2");
    p.population = o.population;
  }
  if (o.given.count("--stall")) {
    if (o.stall < 0) throw std::invalid_argument("--stall " + std::to_string(o.stall) + ": expected >= 0");
    p.stall = o.stall;
  }
  return p;
}

// The courses by name (or file), the set-aside ones after them when asked,
// and the conditions chosen by name.
study::RobustnessParams RobustParams(const StudyOpts& o) {
  study::RobustnessParams p = o.robust;
  const std::vector<std::string> courses = o.courses.empty() ? study::RobustnessCourses() : o.courses;
  const std::vector<std::string> set_aside = study::AsideCourses();
  std::set<std::string> named;
  auto load = [&](const std::string& ref) {
    if (!named.insert(ref).second) return;  // named twice, or again by --aside
    sim::Course c;
    try {
      c = config::LoadCourse(ref, ".");
    } catch (const std::exception& e) {
      throw std::invalid_argument("--courses " + ref + ": " + e.what());
    }
    if (c.name.empty()) c.name = ref;  // a course file need not name itself
    p.courses.push_back(c);
    // A course set aside is reported apart however it was asked for.
    p.aside.push_back(std::find(set_aside.begin(), set_aside.end(), ref) != set_aside.end());
  };
  for (const auto& c : courses) load(c);
  if (o.aside)
    for (const auto& c : set_aside) load(c);
  if (!o.conditions.empty()) {
    std::vector<study::Condition> chosen;
    for (const auto& name : o.conditions) {
      auto it = std::find_if(p.conditions.begin(), p.conditions.end(), [&](const auto& c) { return c.name == name; });
      if (it == p.conditions.end()) {
        std::vector<std::string> names;
        for (const auto& c : p.conditions) names.push_back("'" + c.name + "'");
        throw std::invalid_argument("--conditions '" + name + "': expected " + learn::JoinNames(names));
      }
      chosen.push_back(*it);
    }
    p.conditions = chosen;
  }
  p.only = o.learners;
  p.learner = o.learner.Params();
  for (const auto& name : learn::LearnerNames(learn::LearnerInput::kMemory)) learn::FindLearner(name).validate(p.learner);
  p.seed = o.table.seed;
  if (o.given.count("--eval-seeds")) p.eval_seeds = o.table.eval_seeds;
  if (o.given.count("--memory-seconds")) p.memory_seconds = o.table.memory_seconds;
  if (o.given.count("--q-seconds")) p.q_seconds = o.table.q_seconds;
  if (o.given.count("--balance")) {
    if (!(o.balance >= 0 && o.balance <= 1)) throw std::invalid_argument("--balance " + TextNumber(o.balance) + ": expected 0 to 1");
    p.class_balance = o.balance;
  }
  if (o.given.count("--restarts")) {
    if (o.restarts < 1 || o.restarts > 64)
      throw std::invalid_argument("--restarts " + std::to_string(o.restarts) + ": expected 1 to 64");
    p.restarts = o.restarts;
  }
  p.Validate();
  return p;
}

std::string Held(int held, int of) { return std::to_string(held) + "/" + std::to_string(of); }

// One learner in one condition: its worst course of the set (aside apart),
// the runs' median reversals, the aside courses summed, and every course.
struct ConditionCells {
  std::string worst, reversals, aside;
  json cells = json::array();
};

ConditionCells SummarizeCondition(const study::Robustness& r, const study::RobustnessRow& row, size_t ci) {
  ConditionCells out;
  int worst = -1, of = 0, aside_held = 0, aside_of = 0;
  std::string where;
  std::vector<double> rev;
  for (size_t j = 0; j < r.courses.size(); ++j) {
    const auto& cell = row.cells[ci][j];
    if (r.aside[j]) {
      aside_held += cell.held, aside_of += cell.followers;
    } else {
      rev.insert(rev.end(), cell.turn_reversals_per_min.begin(), cell.turn_reversals_per_min.end());
      if (worst < 0 || cell.held < worst) worst = cell.held, of = cell.followers, where = r.courses[j];
    }
    out.cells.push_back({{"course", r.courses[j]}, {"aside", static_cast<bool>(r.aside[j])}, {"held", cell.held},
                         {"followers", cell.followers}, {"lost_events", cell.lost_events},
                         {"turn_reversals_per_min", cell.turn_reversals_per_min},
                         {"mean_distance_m", cell.mean_distance}});
  }
  out.worst = worst < 0 ? "-" : Held(worst, of) + (worst < of ? " " + where : "");
  out.reversals = rev.empty() ? "-" : Fixed(Median(rev), 1);
  out.aside = Held(aside_held, aside_of);
  return out;
}

json RobustnessJson(const study::RobustnessParams& p, const study::Robustness& r, json learners) {
  json conds = json::array();
  for (const auto& c : p.conditions)
    conds.push_back({{"name", c.name}, {"sensor_noise", c.sensor_noise}, {"left_gain", c.left_gain},
                     {"sensor_offset_m", c.sensor_offset}, {"loudness", c.loudness}});
  json out = {{"memories", p.memories}, {"eval_seeds", p.eval_seeds}, {"memory_seconds", p.memory_seconds},
              {"seed", p.seed}, {"conditions", conds}, {"courses", r.courses}, {"aside", r.aside},
              {"learners", std::move(learners)}};
  if (p.class_balance) out["class_balance"] = *p.class_balance;
  if (p.restarts) out["restarts"] = *p.restarts;
  return out;
}

// Learner x course, in the first (baseline) condition.
void PrintBaseline(const study::Robustness& r, const study::RobustnessParams& p) {
  std::cout << "Robustness: per learner and condition, " << p.memories << " followers (each from its own memory of "
            << Fixed(p.memory_seconds, 0) << " s recorded in that condition, or its own GA, teacher or Q-learning run), "
            << "each judged on every course in the same condition over " << p.eval_seeds
            << " evaluation seed(s); a follower holds when it completes every run without losing the leader\n";
  std::vector<std::vector<std::string>> t = {{"held, " + r.conditions[0]}};
  for (size_t j = 0; j < r.courses.size(); ++j) t[0].push_back(r.courses[j] + (r.aside[j] ? " (aside)" : ""));
  for (const auto& row : r.rows) {
    t.push_back({row.learner});
    for (const auto& cell : row.cells[0]) t.back().push_back(Held(cell.held, cell.followers));
  }
  std::cout << "\nfollowers holding per learner x course (" << r.conditions[0] << ")\n";
  PrintTable(t);
}

json RenderRobustness(const study::Robustness& r, const study::RobustnessParams& p) {
  PrintBaseline(r, p);
  // Learner x condition.
  std::vector<std::vector<std::string>> w = {{"worst course held"}}, v = {{"turn reversals/min"}},
                                        a = {{"aside courses held"}};
  for (const auto& c : r.conditions) w[0].push_back(c), v[0].push_back(c), a[0].push_back(c);
  json rows = json::array();
  for (const auto& row : r.rows) {
    w.push_back({row.learner});
    v.push_back({row.learner});
    a.push_back({row.learner});
    json conds = json::array();
    for (size_t ci = 0; ci < r.conditions.size(); ++ci) {
      ConditionCells c = SummarizeCondition(r, row, ci);
      w.back().push_back(c.worst);
      v.back().push_back(c.reversals);
      a.back().push_back(c.aside);
      conds.push_back({{"condition", r.conditions[ci]}, {"courses", std::move(c.cells)}});
    }
    for (const auto& f : row.failures) std::cerr << "shoal: warning: " << row.learner << ": " << f << "\n";
    rows.push_back({{"learner", row.learner}, {"conditions", conds}, {"failures", row.failures},
                    {"learn_wall_s_median", row.learn_wall.empty() ? 0.0 : Median(row.learn_wall)}});
  }
  std::cout << "\nthe worst course per learner x condition (followers holding there, and where)\n";
  PrintTable(w);
  if (std::find(r.aside.begin(), r.aside.end(), true) != r.aside.end()) {
    std::cout << "\nthe courses set aside, followers holding summed over them\n";
    PrintTable(a);
  }
  std::cout << "\nmedian turn-command reversals per minute over every run on the courses (within 5 deg of zero course "
               "difference)\n";
  PrintTable(v);
  return RobustnessJson(p, r, std::move(rows));
}

// A flag of one part given to another would be dropped silently: refused.
void RefuseOtherParts(const StudyOpts& o) {
  const bool robust = o.part == "robustness";
  const bool ambiguity = o.part == "ambiguity", table = o.part == "all" || o.part == "table",
             efficiency = o.part == "all" || o.part == "efficiency", model = o.part == "model";
  std::vector<std::pair<std::string, bool>> used = {
      {"--table-seeds", table}, {"--eval-seeds", table || model || robust}, {"--memory-seconds", table || robust},
      {"--q-seconds", table || robust}, {"--memories", robust}, {"--courses", robust}, {"--conditions", robust},
      {"--aside", robust}, {"--no-plot", robust},
      {"--ears", model}, {"--candidate-gains", model}, {"--per-gain", model}, {"--generations", model},
      {"--model-tests", model}, {"--fit-seconds", model}, {"--fit-explore", model},
      {"--budgets", efficiency}, {"--q-budgets", efficiency}, {"--ga-generations", efficiency},
      {"--seeds", efficiency}, {"--ambiguity-seeds", ambiguity}, {"--source", ambiguity},
      {"--population", ambiguity}, {"--stall", ambiguity}, {"--balance", robust}, {"--restarts", robust}};
  for (const auto& [flag, here] : used)
    if (!here && o.given.count(flag)) throw std::invalid_argument(flag + ": not used by --part " + o.part);
  if (!ambiguity && !robust && !o.learner.Given().empty())
    throw std::invalid_argument(o.learner.Given().front() + ": not used by --part " + o.part +
                                " (the table and efficiency learn with each learner's defaults; ambiguity and robustness take them)");
}

study::ModelRankParams ModelParams(const StudyOpts& o) {
  study::ModelRankParams p = o.model;
  if (o.ears.size() != 2) throw std::invalid_argument("--ears: expected LEFT,RIGHT (two gains)");
  p.left_gain = o.ears[0];
  p.right_gain = o.ears[1];
  if (o.given.count("--eval-seeds")) p.eval_seeds = o.table.eval_seeds;
  p.seed = o.table.seed;
  p.Validate();
  return p;
}

json RenderModelRank(const study::ModelRank& r, const study::ModelRankParams& p) {
  std::cout << "Does the farm's model rank controllers as the robot does? The robot's ears: left " << Fixed(p.left_gain, 2)
            << " right " << Fixed(p.right_gain, 2) << "; " << r.candidates.size() << " candidates (GA, "
            << p.generations << " generations, grown for left-ear gains";
  for (double g : p.candidate_gains) std::cout << " " << Fixed(g, 2);
  std::cout << "); robot: two-lap test, median of " << p.eval_seeds << " seeds; models: the GA's follow task, "
            << p.model_tests << " random tests, the same for every candidate\n"
            << "prior model:  " << r.prior.Text() << "\nfitted model: " << r.fitted.Text() << "  (from "
            << Fixed(p.memory_seconds, 0) << " s "
            << (p.explore ? "explored with the purposeful-but-random explorer" : "of the robot following with its controller grown for matched ears")
            << ")\n";
  std::vector<std::vector<std::string>> t = {
      {"grown for left gain", "GA seed", "robot: mean d [m]", "robot: lost-leader events", "prior model [m]", "fitted model [m]"}};
  json cands = json::array();
  for (const auto& c : r.candidates) {
    t.push_back({Fixed(c.grown_for, 2), std::to_string(c.seed), Fixed(c.robot, 3),
                 std::to_string(c.robot_lost) + "/" + std::to_string(p.eval_seeds), Fixed(c.prior, 3), Fixed(c.fitted, 3)});
    cands.push_back({{"grown_for_left_gain", c.grown_for}, {"seed", c.seed}, {"robot_mean_distance_m", c.robot},
                     {"robot_lost_leader_events", c.robot_lost}, {"prior_model_m", c.prior}, {"fitted_model_m", c.fitted}});
  }
  PrintTable(t);
  std::cout << "Spearman rank correlation with the robot's scores: prior model " << Fixed(r.rho_prior, 3)
            << ", fitted model " << Fixed(r.rho_fitted, 3) << "\nthe robot's mean distance with each model's pick: prior "
            << Fixed(r.robot_of_prior_best, 3) << " m, fitted " << Fixed(r.robot_of_fitted_best, 3) << " m (best of all "
            << Fixed(r.robot_best, 3) << " m)\n";
  auto model = [](const learn::RobotModel& m) {
    return json{{"left_gain", m.left_gain}, {"right_gain", m.right_gain}, {"sensor_noise", m.sensor_noise},
                {"top_speed", m.top_speed}, {"pairs", m.pairs}};
  };
  return {{"ears", {p.left_gain, p.right_gain}}, {"explore", p.explore}, {"prior", model(r.prior)},
          {"fitted", model(r.fitted)}, {"candidates", cands}, {"spearman_prior", r.rho_prior},
          {"spearman_fitted", r.rho_fitted}, {"robot_of_prior_best_m", r.robot_of_prior_best},
          {"robot_of_fitted_best_m", r.robot_of_fitted_best}, {"robot_best_m", r.robot_best}};
}

int RunStudy(const StudyOpts& o) {
  RefuseOtherParts(o);
  // Every setting is checked before any part runs.
  o.table.Validate();
  o.efficiency.Validate();
  const std::optional<study::AmbiguityStudyParams> ap =
      o.part == "ambiguity" ? std::optional(AmbiguityParams(o)) : std::nullopt;
  const std::optional<study::ModelRankParams> mp = o.part == "model" ? std::optional(ModelParams(o)) : std::nullopt;
  const std::optional<study::RobustnessParams> rp =
      o.part == "robustness" ? std::optional(RobustParams(o)) : std::nullopt;
  json report = {{"kind", "study"}, {"seed", o.table.seed}, {"created_utc", NowUtc()}};
  ThreadPool pool(o.threads);
  const study::StudySetup setup = Setup(o.set);
  study::TableParams tp = o.table;
  tp.only = o.learners;
  if (o.part == "all" || o.part == "table") report["table_7_1"] = RenderTable(study::Table71(setup, tp, pool), tp);
  if (o.part == "all" || o.part == "efficiency") {
    study::EfficiencyParams ep = o.efficiency;
    ep.seed = o.table.seed;
    report.update(RenderEfficiency(study::SampleEfficiency(setup, ep, pool), ep.seeds));
  }
  if (ap) report["ambiguity"] = RenderAmbiguity(study::AmbiguityStudy(AmbiguityInputs(o.source, o.set), *ap, pool), *ap);
  if (mp) report["model_rank"] = RenderModelRank(study::RankModels(setup, *mp, pool), *mp);
  if (rp) report["robustness"] = RenderRobustness(study::RobustnessStudy(setup, *rp, pool), *rp);
  const std::string path = (std::filesystem::path(o.out) / "study.json").string();
  WriteJson(path, report);
  if (rp && !o.no_plot) Plot("plot_robustness.py", path, (std::filesystem::path(o.out) / "robustness").string());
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
  cmd->add_option("--seconds", o->p.seconds, "Robot experience, s")->capture_default_str();
  cmd->add_option("--alpha", o->p.alpha, "Learning rate")->capture_default_str();
  cmd->add_option("--gamma", o->p.gamma, "Discount")->capture_default_str();
  cmd->add_option("--epsilon", o->p.epsilon, "Exploration probability")->capture_default_str();
  cmd->add_option("--decide-every", o->p.decide_every, "Ticks between decisions")->capture_default_str();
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
  auto* cmd = app.add_subcommand("study", "Every learner side by side (Table 7.1 measured), sample efficiency (robot-seconds "
                                          "each needs to match classic logic), the front/back ambiguity of learned followers");
  auto o = std::make_shared<StudyOpts>();
  cmd->add_option("--part", o->part, "all (table and efficiency), table, efficiency, ambiguity, model (does the "
                                     "farm's fitted model rank controllers as the robot does), or robustness (every "
                                     "learner on other courses and conditions)")
      ->check(CLI::IsMember({"all", "table", "efficiency", "ambiguity", "model", "robustness"}));
  cmd->add_option("--memories", o->robust.memories, "robustness: followers per learner and condition (each its own memory or run)")
      ->capture_default_str();
  cmd->add_option("--courses", o->courses, "robustness: courses judged on, built-in names or files (default: " +
                                               learn::JoinNames(study::RobustnessCourses()) + ")")->delimiter(',');
  cmd->add_option("--conditions", o->conditions, "robustness: only these conditions, by name ('noise 6%', 'left gain 0.7')")
      ->delimiter(',');
  cmd->add_flag("--aside", o->aside, "robustness: judge on the courses set aside while tuning too (" +
                                         learn::JoinNames(study::AsideCourses()) + "); the seeds set aside are --seed 1001");
  cmd->add_flag("--no-plot", o->no_plot, "robustness: skip the heat-map PNG");
  cmd->add_option("--ears", o->ears, "model: the robot's true ear gains LEFT,RIGHT")->delimiter(',')->capture_default_str();
  cmd->add_option("--candidate-gains", o->model.candidate_gains, "model: left-ear gains the candidates are grown for (1 among them)")
      ->delimiter(',')->capture_default_str();
  cmd->add_option("--per-gain", o->model.candidates_per_gain, "model: candidates (GA seeds) per gain")->capture_default_str();
  cmd->add_option("--generations", o->model.generations, "model: each candidate's GA generations")->capture_default_str();
  cmd->add_option("--model-tests", o->model.model_tests, "model: random follow-task tests per candidate on each model")->capture_default_str();
  cmd->add_option("--fit-seconds", o->model.memory_seconds, "model: seconds of the memory the model is fitted to")->capture_default_str();
  cmd->add_flag("--fit-explore", o->model.explore, "model: record that memory with the purposeful-but-random explorer "
                                                   "(default: the robot following with its controller)");
  cmd->add_option("--table-seeds", o->table.table_seeds, "table: memories (and GA, teacher, Q-learning runs) per learner")->capture_default_str();
  cmd->add_option("--learners", o->learners, "table, robustness: only these rows (names as in the table); ambiguity: these learners")->delimiter(',');
  cmd->add_option("--eval-seeds", o->table.eval_seeds, "table, robustness (default 1 there): evaluations per follower (and course)")->capture_default_str();
  cmd->add_option("--memory-seconds", o->table.memory_seconds, "table, robustness: length of each purposeful-but-random memory")->capture_default_str();
  cmd->add_option("--q-seconds", o->table.q_seconds, "table, robustness: Q-learning's online experience")->capture_default_str();
  cmd->add_option("--budgets", o->efficiency.budgets, "efficiency: exploration seconds tried for the memory learners")
      ->delimiter(',')->capture_default_str();
  cmd->add_option("--q-budgets", o->efficiency.q_budgets, "efficiency: experience seconds at which Q-learning is judged")
      ->delimiter(',')->capture_default_str();
  cmd->add_option("--ga-generations", o->efficiency.ga_generations, "efficiency: generations at which the chapter-3 GA is judged")
      ->delimiter(',')->capture_default_str();
  cmd->add_option("--seeds", o->efficiency.seeds, "efficiency: evaluation seeds per judgement")->capture_default_str();
  cmd->add_option("--seed", o->table.seed, "Seed of learning (table, efficiency: of exploration and Q-learning too; "
                                           "ambiguity: the GA's, memories are --ambiguity-seeds; robustness: the first memory's, "
                                           "and its evaluation noise's)")->capture_default_str();
  cmd->add_option("--ambiguity-seeds", o->ambiguity_seeds, "ambiguity: memory seeds A-B")->capture_default_str();
  cmd->add_option("--source", o->source, "ambiguity: the memories' source, stationary or passing")
      ->check(CLI::IsMember({"stationary", "passing"}))->capture_default_str();
  o->learner.AddTo(cmd->add_option_group("learner", "ambiguity, robustness: every follower is learned with these (as shoal learn)"));
  cmd->add_option("--population", o->population, "ambiguity: GA population (default: each learner's, shoal learn --list)");
  cmd->add_option("--balance", o->balance,
                  "robustness: the memory learners' per-class fitness weighs the worst class this much (0..1; as "
                  "shoal learn --balance; default: each learner's)");
  cmd->add_option("--restarts", o->restarts,
                  "robustness: independent GA runs per memory learner, the best score kept (as shoal learn --restarts)");
  cmd->add_option("--stall", o->stall, "ambiguity: generations without a better network before the GA stops (default: each learner's)");
  cmd->add_option("--set", o->set, "Overrides of the built-in scenario in text format, e.g. "
                                   "'evaluate { controller { switch_margin: 0.1 } }'");
  cmd->add_option("--threads", o->threads, "GA threads (0 = all cores)");
  cmd->add_option("-o,--out", o->out, "Report folder");
  cmd->callback([o, run, cmd] {
    o->given = GivenOptions(*cmd);
    *run = [o] { return RunStudy(*o); };
  });
}

}  // namespace shoal::cli
