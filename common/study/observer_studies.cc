#include "common/study/observer_studies.h"

#include <cmath>
#include <stdexcept>

#include "common/acoustics/render.h"
#include "common/base/stats.h"
#include "common/control/make_controller.h"
#include "common/evaluate/explore.h"
#include "common/memory/memory_ops.h"

namespace shoal::study {
namespace {

void Tally(DetectionStudy* s) {
  for (size_t k = 0; k < s->faulty.size(); ++k) {
    const auto& fr = s->faulty[k];
    const auto& qr = s->quiet[k];
    if (fr.goal_delay_s && fr.surprise_delay_s) s->leads.push_back(*fr.goal_delay_s - *fr.surprise_delay_s);
    const double gd = fr.goal_delay_s.value_or(HUGE_VAL), sd = fr.surprise_delay_s.value_or(HUGE_VAL);
    s->surprise_first += sd < gd;
    s->goal_first += gd < sd;
    s->quiet_goal_alarms += static_cast<int>(qr.goal_alarm_ticks.size());
    s->quiet_surprise_alarms += qr.surprise_alarms_before;
  }
}

}  // namespace

void DetectionStudyParams::Validate() const {
  if (seeds < 1) throw std::invalid_argument("seeds = " + std::to_string(seeds) + ": expected >= 1");
  if (calibration_seeds < 1)
    throw std::invalid_argument("calibration_seeds = " + std::to_string(calibration_seeds) + ": expected >= 1");
  if (false_alarms < 0) throw std::invalid_argument("false_alarms = " + std::to_string(false_alarms) + ": expected >= 0");
}

// Calibration on seeds of their own, never scored: both rules at their most
// sensitive with at most `false_alarms` alarms over those runs without a
// fault; then the scored seeds, with and without the fault.
DetectionStudy RunDetectionStudy(observer::DetectionParams p, const sim::LeaderPlan& plan,
                                 const std::function<formation::ControllerFactory(uint64_t)>& factory,
                                 const DetectionStudyParams& sp) {
  sp.Validate();
  p.Validate();
  DetectionStudy s;
  const double dt = p.formation.sim.dt;
  s.calibration_first = sp.first_seed + 1000;
  std::vector<uint64_t> calib_seeds;
  for (int k = 0; k < sp.calibration_seeds; ++k) calib_seeds.push_back(s.calibration_first + static_cast<uint64_t>(k));
  s.default_low_fraction = p.goal.low_fraction;
  if (sp.calibrate_goal) p.goal.low_fraction = observer::CalibrateGoalRule(p, plan, factory, calib_seeds, sp.false_alarms);
  s.low_fraction = p.goal.low_fraction;
  std::vector<observer::DetectionRun> calib;
  for (uint64_t seed : calib_seeds) calib.push_back(observer::RunDetection(p, plan, factory(seed), seed, false));
  s.threshold = sp.threshold ? *sp.threshold : observer::CalibrateThreshold(calib, sp.false_alarms);
  for (auto& r : calib) {
    observer::ScoreSurprise(&r, s.threshold, dt);
    s.calibration_goal_alarms += static_cast<int>(r.goal_alarm_ticks.size());
    s.calibration_surprise_alarms += r.surprise_alarms_before;
  }
  for (int k = 0; k < sp.seeds; ++k) {
    const uint64_t seed = sp.first_seed + static_cast<uint64_t>(k);
    s.quiet.push_back(observer::RunDetection(p, plan, factory(seed), seed, false));
    s.faulty.push_back(observer::RunDetection(p, plan, factory(seed), seed, true));
    observer::ScoreSurprise(&s.quiet.back(), s.threshold, dt);
    observer::ScoreSurprise(&s.faulty.back(), s.threshold, dt);
  }
  Tally(&s);
  s.window_s = p.formation.duration - p.build_at_s - p.count_after_build_s;
  return s;
}

TrapStudy RunTrapStudy(const observer::TrapParams& tp, const ObserverStudyParams& sp) {
  const auto body = control::BodyLimits::From(tp.sim);
  TrapStudy s;
  for (int k = 0; k < sp.seeds; ++k) {
    const uint64_t seed = sp.first_seed + static_cast<uint64_t>(k);
    const std::vector<memory::SensorActionPair> m = sp.memory ? *sp.memory : evaluate::PurposefulMemory(100, seed);
    auto classic = [&] {
      return control::MakeController(control::ParseControllerSpec("classic"), body, tp.sim.dt, {}, Rng(seed));
    };
    TrapSeed t;
    t.seed = seed;
    auto greedy = classic();
    t.greedy = observer::RunSourceBehind(tp, *greedy, seed);
    const std::string where = sp.memory ? sp.memory_name : "the purposeful memory of seed " + std::to_string(seed);
    observer::GraphObserver obs = observer::GraphObserver::FromMemoryOf(where, m, sp.graph, sp.observer, tp.sim.dt);
    t.clusters = obs.experienced();
    observer::ObservedController guided(classic(), body, sp.observer.escape);
    guided.set_observer(&obs);
    t.guided = observer::RunSourceBehind(tp, guided, seed);
    s.greedy_escaped += t.greedy.escaped;
    s.guided_escaped += t.guided.escaped;
    if (t.guided.escaped) s.guided_times_s.push_back(t.guided.time_s);
    s.runs.push_back(std::move(t));
  }
  return s;
}

WallRun RunWall(bool wall, uint64_t seed, observer::GraphObserver* obs, bool escape,
                std::vector<memory::SensorActionPair>* pairs) {
  formation::FormationParams fp;
  fp.robots = 2;
  fp.duration = 30;
  fp.settle_time = 2;
  fp.start_heading_jitter = 0;
  fp.seed = seed;
  fp.record = false;
  acoustics::RenderParams rp;
  rp.harmonic_level = 0.3;
  rp.noise = 1e-4;
  rp.seed = seed;
  if (wall) rp.wall = acoustics::Wall{.point = {0, 1.0}, .normal = {0, -1}, .reflection = 0.8};
  fp.ears = acoustics::AcousticEarsFactory(rp, fp.sim);
  struct Straight : sim::LeaderPilot {
    sim::Action Next(const sim::RobotState&, const sim::SimParams& p, Rng&) override { return {0, 0.5 * p.top_speed}; }
  } line;
  control::ClassicLogicParams cl;
  cl.on_center = 0.1;
  cl.turn_fraction = 0.3;
  cl.cruise_fraction = 0.75;
  const auto body = control::BodyLimits::From(fp.sim);
  WallRun out;
  const auto result = formation::RunFormation(
      fp, line, 0.0, {0, 0},
      [&](int) {
        auto c = std::make_unique<observer::ObservedController>(
            std::make_unique<control::ClassicLogicController>(cl, body), body, escape);
        c->set_observer(obs);
        // The controller goes with the run: what is wanted of it is kept as it happens.
        c->on_pair = [&, escape](const memory::SensorActionPair& q, const observer::Observation* ob) {
          if (pairs) pairs->push_back(q);
          out.drove += ob && escape && ob->escaping;
        };
        return c;
      },
      [&](const sim::World& w) {
        out.max_y = std::max(out.max_y, w.robot(1).pos.y);
        out.crossed = out.crossed || w.robot(1).pos.y >= 1.0;
      });
  out.final_distance = result.pairs.empty() ? 0 : result.pairs[0].final;
  if (obs) out.counts = obs->counts();
  return out;
}

WallStudy RunWallStudy(const ObserverStudyParams& sp) {
  constexpr double kDt = 0.02;  // RunWall's world
  WallStudy s;
  for (int k = 0; k < sp.seeds; ++k) {
    WallSeed w;
    w.seed = sp.first_seed + static_cast<uint64_t>(k);
    std::vector<memory::SensorActionPair> own;
    w.open = RunWall(false, w.seed, nullptr, false, &own);
    w.greedy = RunWall(true, w.seed, nullptr, false, nullptr);
    s.greedy_reached += w.greedy.crossed;
    std::optional<observer::GraphObserver> obs;
    try {
      for (auto& q : own) q.action = memory::DiscreteAction(q.turn, observer::kStraightFraction * M_PI * kDt);
      if (sp.memory) own = *sp.memory;  // the memory instead of its own drive
      obs.emplace(observer::GraphObserver::FromMemory(std::span(own).subspan(sp.memory ? 0 : 100), sp.graph,
                                                      sp.observer, kDt));
    } catch (const std::invalid_argument& e) {
      if (sp.memory) throw std::invalid_argument(sp.memory_name + ": " + e.what());
      w.no_graph = e.what();
      s.runs.push_back(std::move(w));
      continue;
    }
    w.guided = RunWall(true, w.seed, &*obs, sp.observer.escape, nullptr);
    s.guided_reached += w.guided->crossed;
    s.runs.push_back(std::move(w));
  }
  return s;
}

std::vector<PostulateRow> RunPostulateStudy(const evaluate::EvaluationParams& ep, const ObserverStudyParams& sp) {
  observer::ObserverParams with = sp.observer, without = sp.observer;
  with.mirror = with.interpolate = with.extrapolate = true;
  without.mirror = without.interpolate = without.extrapolate = false;
  const auto body = control::BodyLimits::From(ep.sim);
  using Pairs = std::vector<memory::SensorActionPair>;
  const std::vector<std::pair<std::string, std::function<Pairs(const Pairs&)>>> cuts = {
      {"whole", [](const Pairs& m) { return m; }},
      {"no right turns", [](const Pairs& m) { return memory::WithoutAction(m, 1); }},
      {"never near (louder half dropped)", [](const Pairs& m) {
         std::vector<double> i;
         for (const auto& q : m) i.push_back(q.intensity);
         const double median = Median(i);
         Pairs out;
         for (const auto& q : m)
           if (q.intensity <= median) out.push_back(q);
         return out;
       }}};
  std::vector<PostulateRow> rows;
  for (const auto& [name, cut] : cuts)
    for (bool post : {false, true}) {
      PostulateRow row;
      row.memory = name;
      row.postulates = post;
      for (int k = 0; k < sp.seeds; ++k) {
        const uint64_t seed = sp.first_seed + static_cast<uint64_t>(k);
        const Pairs m = cut(evaluate::PurposefulMemory(100, seed));
        std::optional<observer::GraphController> c;
        try {
          c.emplace(observer::GraphObserver::FromMemory(m, sp.graph, post ? with : without, ep.sim.dt), body);
        } catch (const std::invalid_argument&) {
          ++row.no_graph;  // the memory gives no graph (no goal): nothing to follow with
          continue;
        }
        evaluate::EvaluationParams e = ep;
        e.seed = seed;
        const evaluate::EvaluationResult r = evaluate::Evaluate(e, *c);
        row.held += r.completed && r.lost_events == 0;
        row.mean_distance.push_back(r.mean_distance);
        row.turn_reversals_per_min.push_back(r.turn_reversals_per_min);
        row.ticks_on_postulated.push_back(static_cast<double>(c->on_postulated()));
      }
      rows.push_back(std::move(row));
    }
  return rows;
}

}  // namespace shoal::study
