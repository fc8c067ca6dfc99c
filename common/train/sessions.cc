#include "common/train/sessions.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <tuple>

#include "common/base/rng.h"
#include "common/control/network_controller.h"

namespace shoal::train {
namespace {

FormationTrial TryInFormation(const formation::FormationParams& params, const sim::LeaderPlan& plan,
                              const nn::Network& net) {
  std::unique_ptr<sim::LeaderPilot> pilot = plan.MakePilot();
  const auto shared = std::make_shared<const nn::Network>(net);
  const auto body = control::BodyLimits::From(params.sim);
  const formation::FormationResult r = formation::RunFormation(params, *pilot, plan.start_heading, plan.start, [&](int) {
    return std::make_unique<control::NetworkController>(shared, body);
  });
  return {r.lost_leader_events, r.sibling_min_separation, r.mean_distance, r.collisions_settled};
}

}  // namespace

void SessionsParams::Validate() const {
  if (sessions < 1) throw std::invalid_argument("sessions = " + std::to_string(sessions) + ": expected >= 1");
  if (validation_tests < 1)
    throw std::invalid_argument("validation_tests = " + std::to_string(validation_tests) + ": expected >= 1");
  if (formation.has_value() != leader.has_value())
    throw std::invalid_argument("formation and leader: expected both or neither");
}

int ChooseByValidation(const std::vector<double>& validation) {
  if (validation.empty()) throw std::invalid_argument("no sessions to choose from");
  return static_cast<int>(std::min_element(validation.begin(), validation.end()) - validation.begin());
}

int ChooseInFormation(const std::vector<FormationTrial>& trials, double collision_radius) {
  if (trials.empty()) throw std::invalid_argument("no sessions to choose from");
  std::vector<std::tuple<int, int, double, uint64_t, double>> rank;
  for (const FormationTrial& t : trials) {
    const bool siblings_touch = t.sibling_min_separation <= collision_radius;
    const double margin = std::isfinite(t.sibling_min_separation) ? std::round(10 * t.sibling_min_separation) / 10 : 0.0;
    rank.emplace_back(t.lost_leader_events, siblings_touch ? 1 : 0, -margin, t.contacts, t.mean_distance);
  }
  return static_cast<int>(std::min_element(rank.begin(), rank.end()) - rank.begin());
}

Sessions GrowSessions(const SessionsParams& p, ThreadPool& pool, const SessionProgressFn& progress) {
  p.Validate();
  Sessions out;
  for (int s = 0; s < p.sessions; ++s) {
    TrainParams tp = p.base;
    tp.ga.seed = p.seed + static_cast<uint64_t>(s);
    ga::ProgressFn each;
    if (progress) each = [&, s](const ga::GenerationStats& st) { progress(s, st); };
    out.grown.push_back(GrowController(tp, pool, std::nullopt, each));
  }
  TaskParams validation = p.base.task;
  validation.tests = p.validation_tests;
  for (const TrainResult& r : out.grown) {
    Rng rng = Rng::Derive(p.seed, 0x76616cULL);  // "val": the same tests for every session
    out.validation.push_back(EvaluateNetwork(r.best, validation, rng));
  }
  out.chosen = ChooseByValidation(out.validation);
  if (p.formation) {
    formation::FormationParams f = *p.formation;
    f.record = false;
    for (const TrainResult& r : out.grown) out.trials.push_back(TryInFormation(f, *p.leader, r.best));
    out.chosen = ChooseInFormation(out.trials, f.sim.collision_radius);
  }
  return out;
}

std::vector<CurvePoint> MeanCurve(const std::vector<TrainResult>& grown) {
  size_t longest = 0;
  for (const auto& s : grown) longest = std::max(longest, s.ga.history.size());
  std::vector<CurvePoint> curve;
  for (size_t g = 0; g < longest; ++g) {
    CurvePoint c;
    for (const auto& s : grown)
      if (g < s.ga.history.size()) {
        c.best += s.ga.history[g].best;
        c.mean += s.ga.history[g].mean;
        ++c.sessions;
      }
    c.best /= c.sessions;
    c.mean /= c.sessions;
    curve.push_back(c);
  }
  return curve;
}

}  // namespace shoal::train
