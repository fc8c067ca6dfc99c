#include "common/learn/learn.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

#include "common/base/check.h"
#include "common/base/rng.h"

namespace shoal::learn {
namespace {

const char* kActionName[3] = {"left", "straight", "right"};

nn::Network ToNetwork(const ga::Genome& g, const nn::NetworkShape& shape) {
  std::vector<nn::TransferFunction> t(g.genes.size());
  for (size_t i = 0; i < t.size(); ++i) t[i] = static_cast<nn::TransferFunction>(g.genes[i]);
  return nn::Network(shape, g.weights, std::move(t));
}

struct Scored {
  double score;
  std::array<double, 3> per_action;
  double negatives;
};

// `columns` holds the transformed windows input-major (see DecideMany).
Scored Score(const nn::Network& net, const std::vector<double>& columns, const TrainingSet& set, Fitness f,
             double balance) {
  std::vector<int> choices(set.examples.size());
  net.DecideMany(columns, choices.size(), choices);
  std::array<double, 3> right{}, count{};
  double neg_right = 0, neg_count = 0, earned = 0, best = 0, worst = 0;
  for (size_t i = 0; i < set.examples.size(); ++i) {
    const auto& e = set.examples[i];
    const int choice = choices[i] - 1;  // -1..1
    if (e.rewarded) {
      earned += e.reward[static_cast<size_t>(choice + 1)];
      best += std::max({e.reward[0], e.reward[1], e.reward[2]});
      worst += std::min({e.reward[0], e.reward[1], e.reward[2]});
    }
    if (e.negative) {
      neg_count += 1;
      neg_right += choice != e.action;
    } else {
      const auto a = static_cast<size_t>(e.action + 1);
      count[a] += 1;
      right[a] += choice == e.action;
    }
  }
  Scored s{};
  if (f == Fitness::kReward) {
    // Energy gains can be negative: 0 is the worst choice everywhere, 1 the best.
    s.score = best > worst ? (earned - worst) / (best - worst) : 0;
  }
  s.negatives = neg_count > 0 ? neg_right / neg_count : std::numeric_limits<double>::quiet_NaN();
  double classes = 0, sum = 0, weakest = 1;
  for (size_t a = 0; a < 3; ++a) {
    s.per_action[a] = count[a] > 0 ? right[a] / count[a] : std::numeric_limits<double>::quiet_NaN();
    if (count[a] > 0) sum += s.per_action[a], classes += 1, weakest = std::min(weakest, s.per_action[a]);
  }
  if (f == Fitness::kReward) {
  } else if (f == Fitness::kPercentPerClass) {
    if (neg_count > 0) sum += neg_right / neg_count, classes += 1, weakest = std::min(weakest, neg_right / neg_count);
    const double mean = classes > 0 ? sum / classes : 0;
    s.score = balance > 0 && classes > 0 ? (1 - balance) * mean + balance * weakest : mean;
  } else {
    const double all = count[0] + count[1] + count[2] + neg_count;
    s.score = all > 0 ? (right[0] + right[1] + right[2] + neg_right) / all : 0;
  }
  return s;
}

}  // namespace

std::array<size_t, 3> TrainingSet::per_action() const {
  std::array<size_t, 3> n{};
  for (const auto& e : examples)
    if (!e.negative) ++n[static_cast<size_t>(e.action + 1)];
  return n;
}

size_t TrainingSet::negatives() const {
  size_t n = 0;
  for (const auto& e : examples) n += e.negative;
  return n;
}

void GrowParams::Validate() const {
  SHOAL_THROW_UNLESS(hidden >= 1, "hidden: expected >= 1");
  SHOAL_THROW_UNLESS(class_balance >= 0 && class_balance <= 1,
                     "balance = " + std::to_string(class_balance) + ": expected 0 to 1");
  SHOAL_THROW_UNLESS(restarts >= 1 && restarts <= 64, "restarts = " + std::to_string(restarts) + ": expected 1 to 64");
}

GrowResult GrowNetwork(const TrainingSet& set, const GrowParams& p, ThreadPool& pool, const ga::ProgressFn& progress) {
  SHOAL_THROW_UNLESS(!set.examples.empty(), "training set is empty: the memory held nothing this learner can use");
  SHOAL_THROW_UNLESS(set.history >= 1 && (set.reading_size == 2 || set.reading_size == 3),
                     "training set: history >= 1 and 2 or 3 values per reading expected");
  p.Validate();
  for (const auto& e : set.examples)
    SHOAL_THROW_UNLESS(e.rewarded == (p.fitness == Fitness::kReward),
                       "training set: the reward fitness takes rewarded examples only, and only it does");
  nn::NetworkShape shape;
  shape.inputs = set.history * set.reading_size;
  shape.hidden = p.hidden;
  shape.outputs = 3;
  shape.history = set.history;
  shape.output_kind = nn::OutputKind::kWinnerTakeAll;
  shape.input_transform = p.transform;
  shape.input_min = 0;
  shape.input_max = p.transform == nn::InputTransform::kRelative ? 1.0 : 4.0;
  shape.Validate();
  const auto width = static_cast<size_t>(shape.inputs);
  const size_t n = set.examples.size();
  std::vector<double> window(width), columns(n * width);
  for (size_t i = 0; i < n; ++i) {
    SHOAL_THROW_UNLESS(set.examples[i].window.size() == width, "training example " + std::to_string(i) + " has " +
                                                                   std::to_string(set.examples[i].window.size()) +
                                                                   " values; expected " + std::to_string(width));
    nn::TransformWindow(p.transform, set.reading_size, set.examples[i].window, window);
    for (size_t k = 0; k < width; ++k) columns[k * n + i] = window[k];
  }
  nn::ClampInputs(shape, columns);
  auto fitness = [&](const ga::Genome& g, Rng&) {
    return Score(ToNetwork(g, shape), columns, set, p.fitness, p.class_balance).score;
  };
  std::optional<ga::GaResult> best;
  for (int r = 0; r < p.restarts; ++r) {
    ga::EliteGaParams gp = p.ga;
    gp.minimize = false;
    if (r > 0) gp.seed = Rng::Derive(p.ga.seed, 0x72657374ULL, static_cast<uint64_t>(r)).NextU64();  // "rest"
    ga::EliteGa ga(gp, shape.weight_count(), shape.hidden, nn::kTransferFunctionCount);
    ga::GaResult result = ga.Run(fitness, pool, std::nullopt, progress);
    // The first of equal scores: a later restart must do better to be kept.
    if (!best || result.best_score > best->best_score) best = std::move(result);
  }
  nn::Network net = ToNetwork(best->best, shape);
  const Scored s = Score(net, columns, set, p.fitness, p.class_balance);
  return GrowResult{std::move(net), std::move(*best), s.score, s.per_action, s.negatives};
}

size_t AppendMirrors(TrainingSet& set) {
  const size_t n = set.examples.size(), width = static_cast<size_t>(set.reading_size);
  for (size_t i = 0; i < n; ++i) {
    TrainingExample e = set.examples[i];
    for (size_t t = 0; t + 1 < e.window.size(); t += width) std::swap(e.window[t], e.window[t + 1]);
    e.action = static_cast<int8_t>(-e.action);
    std::swap(e.reward[0], e.reward[2]);
    e.mirrored = true;
    set.examples.push_back(std::move(e));
  }
  return n;
}

std::string TrainingSetCsv(const TrainingSet& set) {
  std::string out = "set,action,negative,mirrored";
  for (int k = 0; k < set.history; ++k)
    for (const char* v : {"L", "R", "I"}) {
      if (v[0] == 'I' && set.reading_size < 3) continue;
      out += std::string(",") + v + "[t-" + std::to_string(set.history - 1 - k) + "]";
    }
  const bool rewarded = !set.examples.empty() && set.examples[0].rewarded;
  if (rewarded) out += ",reward_left,reward_straight,reward_right";
  out += "\n";
  char buf[40];
  for (const auto& e : set.examples) {
    out += e.set + "," + kActionName[e.action + 1] + "," + (e.negative ? "1" : "0") + "," + (e.mirrored ? "1" : "0");
    for (double v : e.window) {
      std::snprintf(buf, sizeof buf, ",%.9g", v);
      out += buf;
    }
    if (rewarded)
      for (double v : e.reward) {
        std::snprintf(buf, sizeof buf, ",%.9g", v);
        out += buf;
      }
    out += "\n";
  }
  return out;
}

std::vector<std::string> Completeness(const TrainingSet& set, bool mirrored,
                                      std::span<const memory::SensorActionPair> memory) {
  std::vector<std::string> w;
  std::array<size_t, 3> taken{};
  for (const auto& q : memory) ++taken[static_cast<size_t>(q.action + 1)];  // memory files hold -1..1 only
  const bool no_turns = !memory.empty() && taken[0] == 0 && taken[2] == 0;
  if (no_turns) w.push_back("memory has no turns at all: explore longer (mirroring cannot make them up)");
  const auto n = set.per_action();
  for (size_t a = 0; a < 3; ++a) {
    const bool turn = a != 1;
    if (turn && no_turns) continue;
    // Mirroring stands in for a missing side only if the other side is there to mirror.
    const bool mirroring_helps = turn && !mirrored && n[2 - a] > 0;
    const std::string advice = mirroring_helps ? "enable mirroring or explore longer"
                                               : "explore longer (the network will not learn to go " +
                                                     std::string(kActionName[a]) + ")";
    if (!memory.empty() && taken[a] == 0 && !(turn && mirrored)) {
      w.push_back(std::string("memory has no ") + kActionName[a] + (turn ? " turns: " : " runs: ") + advice);
      continue;
    }
    if (n[a] > 0) continue;
    w.push_back(std::string("memory has no usable ") + kActionName[a] + (turn ? " turns" : " runs") +
                " for this learner: " + advice);
  }
  return w;
}

}  // namespace shoal::learn
