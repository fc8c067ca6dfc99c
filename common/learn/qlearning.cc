#include "common/learn/qlearning.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "common/base/atomic_file.h"
#include "common/base/check.h"

namespace shoal::learn {

QTable::QTable(int states, int actions) : states_(states), actions_(actions) {
  SHOAL_THROW_UNLESS(states >= 1 && actions >= 1, "Q table: expected at least one state and one action");
  q_.assign(static_cast<size_t>(states) * static_cast<size_t>(actions), 0.0);
}

double QTable::Max(int s) const {
  double m = at(s, 0);
  for (int a = 1; a < actions_; ++a) m = std::max(m, at(s, a));
  return m;
}

int QTable::Best(int s) const {
  int best = 0;
  for (int a = 1; a < actions_; ++a)
    if (at(s, a) > at(s, best)) best = a;
  return best;
}

void QTable::Update(int s, int a, double reward, int next, double alpha, double gamma) {
  double& q = at(s, a);
  q = (1 - alpha) * q + alpha * (reward + gamma * Max(next));
}

void QStates::Validate() const {
  SHOAL_THROW_UNLESS(diff_bins >= 2 && level_bins >= 1, "diff_bins/level_bins: expected >= 2 and >= 1");
  SHOAL_THROW_UNLESS(level_lo > 0 && level_hi > level_lo, "level_lo/level_hi: expected 0 < lo < hi");
}

int QStates::State(double l, double r) const {
  const double big = std::max(l, r);
  const double diff = big > 0 ? (l - r) / big : 0;  // -1 .. 1, > 0 louder on the left
  int d = static_cast<int>(std::floor((diff + 1) / 2 * diff_bins));
  d = std::clamp(d, 0, diff_bins - 1);
  const double level = 0.5 * (l + r);
  int v = 0;
  if (level > level_lo)
    v = static_cast<int>(std::floor(std::log(level / level_lo) / std::log(level_hi / level_lo) * level_bins));
  v = std::clamp(v, 0, level_bins - 1);
  return d * level_bins + v;
}

void QLearnParams::Validate() const {
  states.Validate();
  sim.Validate();
  leader.Validate();
  SHOAL_THROW_UNLESS(alpha > 0 && alpha <= 1, "alpha: expected (0, 1]");
  SHOAL_THROW_UNLESS(gamma >= 0 && gamma < 1, "gamma: expected [0, 1)");
  SHOAL_THROW_UNLESS(epsilon >= 0 && epsilon <= 1, "epsilon: expected [0, 1]");
  SHOAL_THROW_UNLESS(decide_every >= 1, "decide_every: expected >= 1 tick");
  SHOAL_THROW_UNLESS(std::isfinite(seconds) && seconds > 0, "seconds = " + std::to_string(seconds) + ": expected > 0");
  SHOAL_THROW_UNLESS(restart_distance > 0, "restart_distance_m: expected > 0");
}

namespace {

sim::Action ActionOf(int a, const QLearnParams& p, const control::BodyLimits& body, double level) {
  const double turn = p.turn_fraction * body.max_turn_per_step;
  const double speed = level > p.stop_intensity ? 0.0 : p.cruise_fraction * body.top_speed;
  return {a == 0 ? turn : a == 2 ? -turn : 0.0, speed};  // 0 left, 1 straight, 2 right
}

}  // namespace

QLearnResult QLearnOnline(const QLearnParams& p, const std::function<void(const QTable&, double)>& checkpoint,
                          double checkpoint_every) {
  p.Validate();
  Rng pilot_rng = Rng::Derive(p.seed, 0x70696c6fULL), act_rng = Rng::Derive(p.seed, 0x716c726eULL);
  Rng ear_rng = Rng::Derive(p.seed, 0x65617273ULL);
  const control::BodyLimits body = control::BodyLimits::From(p.sim);
  std::vector<sim::RobotState> start(2);
  start[1].pos = {-1.5, 0};
  sim::World world(p.sim, start);
  sim::RandomAutopilot pilot(p.leader);
  QLearnResult out{QTable(p.states.size(), 3), 0, 0, 0, 0};
  const auto steps = static_cast<uint64_t>(std::llround(p.seconds / p.sim.dt));
  const auto every = static_cast<uint64_t>(p.decide_every);
  const bool noisy = p.sim.sensor_noise > 0;
  sim::SensorReading heard = world.Hear(1, 0, noisy ? &ear_rng : nullptr);
  int state = p.states.State(heard.left, heard.right), action = 1;
  double level0 = 0.5 * (heard.left + heard.right), next_checkpoint = checkpoint_every;
  std::vector<sim::Action> acts(2);
  for (uint64_t k = 0; k < steps; ++k) {
    if (k % every == 0) {
      action = act_rng.Bernoulli(p.epsilon) ? static_cast<int>(act_rng.UniformInt(3)) : out.table.Best(state);
      ++out.decisions;
    }
    acts[0] = pilot.Next(world.robot(0), p.sim, pilot_rng);
    acts[1] = ActionOf(action, p, body, 0.5 * (heard.left + heard.right));
    world.Step(acts);
    heard = world.Hear(1, 0, noisy ? &ear_rng : nullptr);
    if ((k + 1) % every == 0) {
      const double level = 0.5 * (heard.left + heard.right);
      const double reward = std::clamp(level0 > 0 ? (level - level0) / level0 : 0.0, -1.0, 1.0);
      const int next = p.states.State(heard.left, heard.right);
      out.table.Update(state, action, reward, next, p.alpha, p.gamma);
      state = next;
      level0 = level;
    }
    // Lost for good: in a lab someone carries the robot back. The restart is
    // counted; its steps are experience like any other.
    if (sim::Distance(world.robot(0).pos, world.robot(1).pos) > p.restart_distance) {
      sim::RobotState back = world.robot(0);
      const double h = back.heading;
      back.pos = back.pos - 1.5 * sim::Vec2{std::cos(h), std::sin(h)};
      back.speed = 0;
      world.set_robot(1, back);
      ++out.restarts;
    }
    ++out.steps;
    out.experience_seconds = static_cast<double>(out.steps) * p.sim.dt;
    if (checkpoint && checkpoint_every > 0 && out.experience_seconds >= next_checkpoint) {
      checkpoint(out.table, out.experience_seconds);
      next_checkpoint += checkpoint_every;
    }
  }
  return out;
}

QPolicyController::QPolicyController(QTable table, const QStates& states, const QLearnParams& p,
                                     const control::BodyLimits& body)
    : table_(std::move(table)), states_(states), p_(p), body_(body) {
  states_.Validate();
  SHOAL_THROW_UNLESS(table_.states() == states_.size() && table_.actions() == 3,
                     "Q table has " + std::to_string(table_.states()) + " states x " + std::to_string(table_.actions()) +
                         " actions; the state space has " + std::to_string(states_.size()) + " x 3");
}

sim::Action QPolicyController::Act(const sim::SensorReading& r) {
  if (ticks_++ % static_cast<uint64_t>(p_.decide_every) == 0) action_ = table_.Best(states_.State(r.left, r.right));
  return ActionOf(action_, p_, body_, 0.5 * (r.left + r.right));
}

std::string FormatQTable(const QTable& t, const QLearnParams& p) {
  std::ostringstream o;
  o.precision(17);
  o << "shoal-qtable 1\n"
    << "diff_bins " << p.states.diff_bins << " level_bins " << p.states.level_bins << " level_lo " << p.states.level_lo
    << " level_hi " << p.states.level_hi << "\n"
    << "decide_every " << p.decide_every << " turn_fraction " << p.turn_fraction << " cruise_fraction "
    << p.cruise_fraction << " stop_intensity " << p.stop_intensity << "\n";
  for (int s = 0; s < t.states(); ++s) {
    for (int a = 0; a < t.actions(); ++a) o << (a ? " " : "") << t.at(s, a);
    o << "\n";
  }
  return o.str();
}

QTable ParseQTable(const std::string& text, const std::string& name, QLearnParams* p) {
  std::istringstream in(text);
  std::string line, key;
  int version = 0;
  auto fail = [&](int at, const std::string& what) -> std::runtime_error {
    return std::runtime_error(name + ":" + std::to_string(at) + ": " + what);
  };
  if (!std::getline(in, line) || std::sscanf(line.c_str(), "shoal-qtable %d", &version) != 1)
    throw fail(1, "expected 'shoal-qtable 1'");
  if (version != 1) throw fail(1, "version " + std::to_string(version) + ": this build reads 1");
  QLearnParams q = *p;
  if (!std::getline(in, line)) throw fail(2, "missing the state space line");
  {
    std::istringstream l(line);
    std::string k1, k2, k3, k4;
    if (!(l >> k1 >> q.states.diff_bins >> k2 >> q.states.level_bins >> k3 >> q.states.level_lo >> k4 >> q.states.level_hi) ||
        k1 != "diff_bins" || k2 != "level_bins" || k3 != "level_lo" || k4 != "level_hi")
      throw fail(2, "expected 'diff_bins N level_bins N level_lo X level_hi X'");
  }
  if (!std::getline(in, line)) throw fail(3, "missing the policy line");
  {
    std::istringstream l(line);
    std::string k1, k2, k3, k4;
    if (!(l >> k1 >> q.decide_every >> k2 >> q.turn_fraction >> k3 >> q.cruise_fraction >> k4 >> q.stop_intensity) ||
        k1 != "decide_every" || k2 != "turn_fraction" || k3 != "cruise_fraction" || k4 != "stop_intensity")
      throw fail(3, "expected 'decide_every N turn_fraction X cruise_fraction X stop_intensity X'");
  }
  try {
    q.states.Validate();
  } catch (const std::invalid_argument& e) {
    throw fail(2, e.what());
  }
  QTable t(q.states.size(), 3);
  for (int s = 0; s < t.states(); ++s) {
    if (!std::getline(in, line)) throw fail(4 + s, "missing row " + std::to_string(s) + " of " + std::to_string(t.states()));
    std::istringstream l(line);
    for (int a = 0; a < 3; ++a)
      if (!(l >> t.at(s, a)) || !std::isfinite(t.at(s, a))) throw fail(4 + s, "expected 3 finite Q values");
  }
  *p = q;
  return t;
}

control::ControllerSpec ParseController(const std::string& text) {
  if (text.rfind("qtable:", 0) != 0) return control::ParseControllerSpec(text);
  const std::string path = text.substr(7);
  std::string body;
  try {
    body = ReadFile(path);
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("controller ") + e.what());
  }
  QLearnParams qp;
  auto table = std::make_shared<const QTable>(ParseQTable(body, path, &qp));
  control::ControllerSpec s;
  s.kind = "qtable";
  s.network_path = path;
  s.custom = [table, qp](const control::BodyLimits& b) {
    return std::make_unique<QPolicyController>(*table, qp.states, qp, b);
  };
  return s;
}

}  // namespace shoal::learn
