#include "common/learn/registry.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "common/base/text.h"
#include "common/base/utc.h"

namespace shoal::learn {
namespace {

// The GA each learner is grown with by default: population 30, stopping
// after 50 generations without a better network, 200 at most; except:
// - sensor prediction, whose fitness is flat (a network scores by summed
//   predicted gains over a few hundred elements, and early GA stalls leave
//   lopsided networks), and whose set is small enough to afford population 60
//   and 100 generations of patience;
// - the reactive, principle-parts and cluster-graph learners, population 100
//   and 100 generations of patience: smaller populations settle for a network
//   that gets one turn class right and not its mirror. Reactive followers from
//   such networks lose the leader at the first turn they cannot make;
//   principle-parts ones, on ears exactly equal with the level falling, go
//   straight (front/back ambiguity: 16 of 20 memories resolve it at 100, 8 of
//   20 at 60).
// The fitness is the percentage per class of §5.5.1, for the reactive learner
// too (the dissertation's §5.3 counts all examples alike, Fitness::kFraction):
// a memory with straight approaches holds mostly "straight" positives, and by
// count a network that never turns scores best. Sensor prediction's is the
// predicted gain.
GrowParams Grow(int population, int stall, Fitness fitness) {
  GrowParams gp;
  gp.ga.population = population;
  gp.ga.generations = 200;
  gp.ga.stall_generations = stall;
  gp.fitness = fitness;
  return gp;
}

std::string Mirrored(bool mirror, const std::string& sep, size_t n, const std::string& what = " mirrored") {
  return mirror ? sep + std::to_string(n) + what : std::string();
}

BuiltSet BuildReactive(const LearnInput& in, const LearnerParams& lp) {
  ReactiveParams p = lp.reactive;
  p.mirror = lp.mirror;
  ReactiveStats st;
  BuiltSet b;
  b.set = ReactiveSet(in.pairs, p, &st);
  std::ostringstream what, params;
  what << "intensity filter (energy change of " << 100 * p.threshold << " % over " << p.step << " pairs): "
       << st.positive << " positive, " << st.negative << " negative, " << st.neutral << " neutral, "
       << st.action_changed << " skipped (action changed within the step)" << Mirrored(p.mirror, ", ", st.mirrored)
       << "\n";
  params << "threshold=" << p.threshold << " step=" << p.step << " positives_only=" << p.positives_only;
  b.summary = what.str();
  b.parameters = params.str();
  if (b.set.examples.empty()) {
    // Every pair fell in the neutral band or changed action within the step:
    // say how the memory's own noise compares with the threshold.
    std::ostringstream h;
    h << "I's noise is about " << std::round(NoiseLevel(in.pairs) * 1000) / 10 << " % a pair against a threshold of "
      << 100 * p.threshold << " % over " << p.step << " pairs; explore longer, nearer the source";
    b.hint = h.str();
  }
  return b;
}

BuiltSet BuildOnboard(const LearnInput& in, const LearnerParams& lp) {
  OnboardParams p = lp.onboard;
  p.mirror = lp.mirror;
  OnboardStats st;
  BuiltSet b;
  b.set = OnboardSet(in.pairs, p, &st);
  b.summary = "onboard estimation: samples labelled source left " + std::to_string(st.per_sector[0]) + ", front " +
              std::to_string(st.per_sector[1]) + ", right " + std::to_string(st.per_sector[2]) +
              Mirrored(p.mirror, "; ", st.mirrored) + "\n";
  b.parameters = "teacher=" + (in.header ? in.header->scenario : std::string());
  return b;
}

BuiltSet BuildSensorPrediction(const LearnInput& in, const LearnerParams& lp) {
  SensorPredictionParams p = lp.sensor_prediction;
  p.mirror = lp.mirror;
  SensorPredictionStats st;
  BuiltSet b;
  b.set = SensorPredictionSet(in.pairs, p, &st);
  std::ostringstream what, params;
  what << "sensor prediction: " << st.situations << " situations of " << p.situation_length << " pairs " << p.step
       << " apart -> Kohonen codebook of " << p.codebook_size << " (mean quantisation error "
       << Fixed(st.quantisation_error, 3) << ")" << Mirrored(p.mirror, " + ", st.mirrored)
       << "; the largest predicted energy gain is left in " << st.best_action[0] << ", straight in "
       << st.best_action[1] << ", right in " << st.best_action[2] << " elements\n";
  params << "codebook_size=" << p.codebook_size << " situation_length=" << p.situation_length << " step=" << p.step
         << " epochs=" << p.epochs << " learning_rate=" << p.learning_rate << " neighbourhood=" << p.neighbourhood;
  b.summary = what.str();
  b.parameters = params.str();
  return b;
}

BuiltSet BuildClusterGraph(const LearnInput& in, const LearnerParams& lp) {
  ClusterGraphParams p = lp.cluster_graph;
  p.mirror = lp.mirror;
  ClusterGraphStats st;
  BuiltSet b;
  ClusterGraph g;
  b.set = ClusterGraphSet(in.pairs, p, &g, &st);
  size_t on_path = 0;
  for (const auto& n : g.nodes) on_path += n.on_path;
  const auto& goal = g.nodes[static_cast<size_t>(g.goals.front())];
  std::ostringstream what, params;
  what << "cluster graph: " << st.situations << " situations of " << p.situation_length << " pairs -> "
       << g.nodes.size() << " clusters (RBF " << p.rbf_threshold << "); goal cluster " << g.goals.front() << " (L "
       << Fixed(goal.left, 2) << ", R " << Fixed(goal.right, 2) << ", I " << Fixed(goal.intensity, 3)
       << ", straight); " << on_path << " clusters on shortest paths to it; " << st.windows
       << " windows: " << st.windows_mixed_action << " changed action" << (p.path_steps ? " (not along a path)" : "")
       << ", " << st.windows_off_path << " off the paths"
       << (p.path_steps ? ", " + std::to_string(st.path_steps) + " path steps of mixed action kept" : "")
       << Mirrored(p.mirror, ", ", st.mirrored) << "\n";
  params << "situation_length=" << p.situation_length << " rbf_threshold=" << p.rbf_threshold
         << " goal_cluster=" << g.goals.front() << " goal_intensity=" << p.goal_intensity << " balance=" << p.balance
         << " path_steps=" << p.path_steps << " stride=" << p.stride
         << " paths=" << (g.paths.length.empty() ? "breadth-first" : "floyd-warshall");
  b.summary = what.str();
  b.parameters = params.str();
  b.graph = std::move(g);
  return b;
}

BuiltSet BuildPrincipleParts(const LearnInput& in, const LearnerParams& lp) {
  PrincipleParams p = lp.principle_parts;
  p.mirror = lp.mirror;
  PrincipleStats st;
  std::vector<PartRun> runs;
  BuiltSet b;
  b.set = PrincipleSet(in.pairs, p, &runs, &st);
  std::ostringstream what, params;
  // The noise estimate is read only where it is reported.
  const double noise = p.noise_z > 0 || b.set.examples.empty() ? NoiseLevel(in.pairs) : 0;
  what << "principle parts (runs of >= " << p.min_run << " pairs): rising " << st.runs[0] << ", stable "
       << st.runs[1] << ", dropping " << st.runs[2] << " (" << st.dropping_borrowed << " borrowed an action, "
       << st.dropping_unused << " unused), fluctuating " << st.runs[3]
       << Mirrored(p.mirror, "; ", st.mirrored, " mirrored examples");
  if (p.noise_z > 0)
    what << "; I's noise about " << std::round(noise * 1000) / 10 << " % a pair, trend smoothed over "
         << 2 * Smoothing(noise, p) + 1 << " pairs";
  what << "\n";
  params << "history=" << p.history << " min_run=" << p.min_run << " trend_window=" << p.trend_window
         << " stable_band=" << p.stable_band << " borrow_gap=" << p.borrow_gap << " stride=" << p.stride
         << " dropping_any_action=" << p.dropping_any_action << " noise_z=" << p.noise_z;
  b.summary = what.str();
  b.parameters = params.str();
  if (b.set.examples.empty()) {
    // What would help, from the memory's own noise: a trend smoothed enough
    // that the band separates rising from stable (robustness study: every
    // memory at 4-6 % noise gives examples at noise_z 2, common/study/README.md).
    PrincipleParams smooth = p;
    smooth.noise_z = 2;
    std::ostringstream h;
    h << "I's noise is about " << std::round(noise * 1000) / 10 << " % a pair against a stable band of "
      << p.stable_band * 100 << " %, so no run of " << p.min_run << " pairs keeps one trend";
    if (p.noise_z < 2)
      h << "; --noise-z 2 smooths the trend over " << 2 * Smoothing(noise, smooth) + 1 << " pairs";
    h << "; or explore longer, nearer the source";
    b.hint = h.str();
  }
  return b;
}

SimLearned GrowInSim(const SimInput& in, const Settings& st, ThreadPool& pool, const ga::ProgressFn& progress) {
  train::TrainParams tp = in.base;
  tp.task.sim.left_gain = in.model.left_gain;
  tp.task.sim.right_gain = in.model.right_gain;
  tp.task.sim.sensor_noise = in.model.sensor_noise;
  tp.task.sim.top_speed = in.model.top_speed;
  tp.ga = st.grow.ga;
  tp.ga.minimize = true;  // a mean distance
  tp.shape.hidden = st.grow.hidden;
  const double far = st.params.sim_model.start_distance_max;
  if (far > 0 && tp.task.task == train::Task::kFollow && !tp.task.sibling_pair)
    tp.task.start_distance_max = std::max(far, tp.task.start_distance);
  std::optional<nn::Network> start;
  if (in.start != nullptr && in.start->shape() == tp.shape) start = *in.start;
  train::TrainResult r = train::GrowController(tp, pool, start, progress);
  SimLearned out{std::move(r.best), std::move(r.ga), {}};
  std::ostringstream params;
  params << "model: " << in.model.Text() << "; population=" << tp.ga.population << " generations=" << tp.ga.generations
         << " stall=" << tp.ga.stall_generations << " hidden=" << tp.shape.hidden
         << " start_distance=" << tp.task.start_distance;
  if (tp.task.start_distance_max > tp.task.start_distance) params << ".." << tp.task.start_distance_max;
  if (start) params << "; started from the robot's network";
  out.provenance = {"ga-sim", params.str(), tp.ga.seed, out.ga.best_score, train::CostKind(tp.task), 0, NowUtc()};
  return out;
}

std::vector<Learner> MakeLearners() {
  std::vector<Learner> l;
  l.push_back({"onboard-estimation", "§4.2.3",
               "a teacher labels readings with the source's sector; the network learns to name it",
               "supervised", LearnerInput::kTeacherSamples, Grow(30, 50, Fitness::kPercentPerClass),
               [](const LearnerParams&) {}, BuildOnboard});
  l.push_back({"reactive", "§5.3",
               "sensor/action pairs after which the level rose (or fell: negatives) by a threshold",
               "supervised (program)", LearnerInput::kMemory, Grow(100, 100, Fitness::kPercentPerClass),
               [](const LearnerParams& p) { p.reactive.Validate(); }, BuildReactive});
  l.push_back({"principle-parts", "§5.5.1",
               "runs of rising, stable and dropping level; dropping runs borrow the action that rose next",
               "supervised (program)", LearnerInput::kMemory, Grow(100, 100, Fitness::kPercentPerClass),
               [](const LearnerParams& p) { p.principle_parts.Validate(); }, BuildPrincipleParts});
  l.push_back({"sensor-prediction", "§6.1-6.2",
               "a Kohonen map of situations predicts each action's energy gain; the network is rewarded by it",
               "unsupervised", LearnerInput::kMemory, Grow(60, 100, Fitness::kReward),
               [](const LearnerParams& p) { p.sensor_prediction.Validate(); }, BuildSensorPrediction});
  l.push_back({"cluster-graph", "§6.3",
               "RBF clusters of situations as a graph; windows on shortest paths to the goal cluster",
               "unsupervised", LearnerInput::kMemory, Grow(100, 100, Fitness::kPercentPerClass),
               [](const LearnerParams& p) { p.cluster_graph.Validate(); }, BuildClusterGraph});
  Learner sim{"ga-sim", "§3.4-3.5",
              "the chapter-3 GA, following a random leader in a simulated model of the robot fitted to its memory",
              "evolutionary (simulation)", LearnerInput::kSimModel, Grow(30, 50, Fitness::kFraction),
              [](const LearnerParams& p) { p.sim_model.Validate(); }, nullptr, GrowInSim};
  sim.grow.ga.generations = 100;
  l.push_back(std::move(sim));
  return l;
}

std::string Spoken(const std::string& name) {
  std::string s = name;
  for (char& c : s)
    if (c == '-') c = ' ';
  return s;
}

std::string Number(double v, LearnerOption::Kind k) {
  if (k == LearnerOption::Kind::kInt) return std::to_string(static_cast<long long>(v));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

using Kind = LearnerOption::Kind;

LearnerOption Opt(std::string flag, Kind kind, std::vector<std::string> learners, std::string help,
                  std::function<void(LearnerParams&, double)> set,
                  std::function<double(const LearnerParams&, const std::string&)> get) {
  LearnerOption o;
  o.flag = std::move(flag);
  o.kind = kind;
  o.learners = std::move(learners);
  o.help = std::move(help);
  o.set = std::move(set);
  o.get = std::move(get);
  return o;
}

std::vector<LearnerOption> MakeOptions() {
  const std::string SP = "sensor-prediction", CG = "cluster-graph", PP = "principle-parts", R = "reactive";
  auto I = [](double v) { return static_cast<int>(v); };
  std::vector<LearnerOption> o;
  o.push_back(Opt("--situation-length", Kind::kInt, {SP, CG}, "pairs per situation",
                  [=](LearnerParams& p, double v) { p.sensor_prediction.situation_length = p.cluster_graph.situation_length = I(v); },
                  [=](const LearnerParams& p, const std::string& l) {
                    return l == CG ? p.cluster_graph.situation_length : p.sensor_prediction.situation_length;
                  }));
  o.push_back(Opt("--situation-step", Kind::kInt, {SP}, "ticks between a situation's pairs",
                  [=](LearnerParams& p, double v) { p.sensor_prediction.step = I(v); },
                  [](const LearnerParams& p, const std::string&) { return p.sensor_prediction.step; }));
  o.push_back(Opt("--codebook-size", Kind::kInt, {SP}, "Kohonen codebook elements",
                  [=](LearnerParams& p, double v) { p.sensor_prediction.codebook_size = I(v); },
                  [](const LearnerParams& p, const std::string&) { return p.sensor_prediction.codebook_size; }));
  o.push_back(Opt("--epochs", Kind::kInt, {SP}, "Kohonen passes over the situations",
                  [=](LearnerParams& p, double v) { p.sensor_prediction.epochs = I(v); },
                  [](const LearnerParams& p, const std::string&) { return p.sensor_prediction.epochs; }));
  o.push_back(Opt("--learning-rate", Kind::kDouble, {SP}, "Kohonen rate at the start",
                  [](LearnerParams& p, double v) { p.sensor_prediction.learning_rate = v; },
                  [](const LearnerParams& p, const std::string&) { return p.sensor_prediction.learning_rate; }));
  o.push_back(Opt("--neighbourhood", Kind::kDouble, {SP}, "Kohonen radius at the start (0: codebook / 4)",
                  [](LearnerParams& p, double v) { p.sensor_prediction.neighbourhood = v; },
                  [](const LearnerParams& p, const std::string&) { return p.sensor_prediction.neighbourhood; }));
  o.push_back(Opt("--rbf-threshold", Kind::kDouble, {CG}, "a new cluster below this RBF value",
                  [](LearnerParams& p, double v) { p.cluster_graph.rbf_threshold = v; },
                  [](const LearnerParams& p, const std::string&) { return p.cluster_graph.rbf_threshold; }));
  o.push_back(Opt("--goal-cluster", Kind::kInt, {CG}, "the goal cluster (-1: the dissertation's rule)",
                  [=](LearnerParams& p, double v) { p.cluster_graph.goal_cluster = I(v); },
                  [](const LearnerParams& p, const std::string&) { return p.cluster_graph.goal_cluster; }));
  o.push_back(Opt("--goal-intensity", Kind::kDouble, {CG}, "intensity the goal should have (-1: the memory's mean)",
                  [](LearnerParams& p, double v) { p.cluster_graph.goal_intensity = v; },
                  [](const LearnerParams& p, const std::string&) { return p.cluster_graph.goal_intensity; }));
  o.push_back(Opt("--floyd-max-clusters", Kind::kInt, {CG},
                  "above this many clusters a breadth-first search toward the goal replaces Floyd-Warshall",
                  [=](LearnerParams& p, double v) { p.cluster_graph.floyd_max_clusters = I(v); },
                  [](const LearnerParams& p, const std::string&) { return p.cluster_graph.floyd_max_clusters; }));
  o.push_back(Opt("--one-action-windows", Kind::kFlag, {CG},
                  "only windows of one action, as the dissertation (default: also windows of mixed action that the "
                  "memory left along a shortest path to the goal)",
                  [](LearnerParams& p, double v) { p.cluster_graph.path_steps = v == 0; },
                  [](const LearnerParams& p, const std::string&) { return p.cluster_graph.path_steps ? 0.0 : 1.0; }));
  o.push_back(Opt("--threshold", Kind::kDouble, {R}, "energy change that counts",
                  [](LearnerParams& p, double v) { p.reactive.threshold = v; },
                  [](const LearnerParams& p, const std::string&) { return p.reactive.threshold; }));
  o.push_back(Opt("--step", Kind::kInt, {R}, "pairs between T(0) and T(1)",
                  [=](LearnerParams& p, double v) { p.reactive.step = I(v); },
                  [](const LearnerParams& p, const std::string&) { return p.reactive.step; }));
  o.push_back(Opt("--positives-only", Kind::kFlag, {R}, "drop the negative set",
                  [](LearnerParams& p, double v) { p.reactive.positives_only = v != 0; },
                  [](const LearnerParams& p, const std::string&) { return p.reactive.positives_only ? 1.0 : 0.0; }));
  o.push_back(Opt("--history", Kind::kInt, {PP}, "readings the network sees",
                  [=](LearnerParams& p, double v) { p.principle_parts.history = I(v); },
                  [](const LearnerParams& p, const std::string&) { return p.principle_parts.history; }));
  o.push_back(Opt("--min-run", Kind::kInt, {PP}, "shortest usable run",
                  [=](LearnerParams& p, double v) { p.principle_parts.min_run = I(v); },
                  [](const LearnerParams& p, const std::string&) { return p.principle_parts.min_run; }));
  o.push_back(Opt("--trend-window", Kind::kInt, {PP}, "pairs over which the trend is judged",
                  [=](LearnerParams& p, double v) { p.principle_parts.trend_window = I(v); },
                  [](const LearnerParams& p, const std::string&) { return p.principle_parts.trend_window; }));
  o.push_back(Opt("--noise-z", Kind::kDouble, {PP},
                  "smooth I's trend until this many noise s.d.s of its change fit in the stable band, from the "
                  "memory's own noise (0: no smoothing)",
                  [](LearnerParams& p, double v) { p.principle_parts.noise_z = v; },
                  [](const LearnerParams& p, const std::string&) { return p.principle_parts.noise_z; }));
  o.push_back(Opt("--stable-band", Kind::kDouble, {PP}, "relative change counted as stable",
                  [](LearnerParams& p, double v) { p.principle_parts.stable_band = v; },
                  [](const LearnerParams& p, const std::string&) { return p.principle_parts.stable_band; }));
  o.push_back(Opt("--stride", Kind::kInt, {PP, CG}, "use every n-th window position",
                  [=](LearnerParams& p, double v) { p.principle_parts.stride = p.cluster_graph.stride = I(v); },
                  [=](const LearnerParams& p, const std::string& l) {
                    return l == CG ? p.cluster_graph.stride : p.principle_parts.stride;
                  }));
  o.push_back(Opt("--borrow-gap", Kind::kInt, {PP},
                  "pairs between a dropping run and the rising run it borrows from",
                  [=](LearnerParams& p, double v) { p.principle_parts.borrow_gap = I(v); },
                  [](const LearnerParams& p, const std::string&) { return p.principle_parts.borrow_gap; }));
  LearnerOption dropping = Opt("--dropping-any-action", Kind::kFlag, {PP},
                               "cut dropping runs by the trend alone, whatever the actions in them (the default); "
                               "--one-action-dropping: one action throughout, as the dissertation",
                               [](LearnerParams& p, double v) { p.principle_parts.dropping_any_action = v != 0; },
                               [](const LearnerParams& p, const std::string&) { return p.principle_parts.dropping_any_action ? 1.0 : 0.0; });
  dropping.negation = "--one-action-dropping";
  o.push_back(dropping);
  o.push_back(Opt("--start-distance-max", Kind::kDouble, {"ga-sim"},
                  "farthest behind its leader (m) a test starts, from the scenario's start distance up; replaces "
                  "the scenario's own range (0: the scenario's train { } as it is)",
                  [](LearnerParams& p, double v) { p.sim_model.start_distance_max = v; },
                  [](const LearnerParams& p, const std::string&) { return p.sim_model.start_distance_max; }));
  o.push_back(Opt("--no-mirror", Kind::kFlag, {}, "Do not add mirrored examples (§5.4)",
                  [](LearnerParams& p, double v) { p.mirror = v == 0; },
                  [](const LearnerParams& p, const std::string&) { return p.mirror ? 0.0 : 1.0; }));
  return o;
}

}  // namespace

void SimModelParams::Validate() const {
  if (!std::isfinite(start_distance_max) || start_distance_max < 0 || start_distance_max > 100) {
    char buf[120];
    std::snprintf(buf, sizeof buf, "'start-distance-max' = %g: expected 0..100 (m; 0: the scenario's train { } as it is)",
                  start_distance_max);
    throw std::invalid_argument(buf);
  }
}

const std::vector<Learner>& Learners() {
  static const std::vector<Learner> learners = MakeLearners();
  return learners;
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string s;
  for (size_t i = 0; i < names.size(); ++i)
    s += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  return s;
}

const Learner& FindLearner(const std::string& name) {
  std::vector<std::string> names;
  for (const Learner& l : Learners()) {
    if (l.name == name) return l;
    names.push_back(l.name);
  }
  throw std::invalid_argument("learner '" + name + "': expected " + JoinNames(names));
}

std::vector<std::string> LearnerNames(LearnerInput input) {
  std::vector<std::string> names;
  for (const Learner& l : Learners())
    if (l.input == input) names.push_back(l.name);
  return names;
}

std::string LearnerOption::DefaultText() const {
  if (kind == Kind::kFlag) return "";
  const LearnerParams defaults;
  const std::string first_learner = learners.empty() ? std::string() : learners.front();
  const double first = get(defaults, first_learner);
  std::string text = "(default " + Number(first, kind);
  // An option shared by learners whose defaults differ says each one's.
  for (size_t i = 1; i < learners.size(); ++i) {
    const double own = get(defaults, learners[i]);
    if (own != first) text += "; " + Spoken(learners[i]) + " " + Number(own, kind);
  }
  return text + ")";
}

const std::vector<LearnerOption>& LearnerOptions() {
  static const std::vector<LearnerOption> options = MakeOptions();
  return options;
}

BuiltSet BuildSet(const Learner& learner, const LearnInput& input, const LearnerParams& params) {
  if (!learner.build)
    throw std::invalid_argument("learner '" + learner.name + "' learns in a simulated model of the robot, not from a " +
                                "training set (the farm runs it; shoal train-sim is the same GA)");
  learner.validate(params);
  return learner.build(input, params);
}

std::vector<std::string> InputWarnings(const Learner& learner, const LearnInput& input, const TrainingSet& set,
                                       bool mirrored) {
  std::vector<std::string> w;
  const bool teacher = learner.input == LearnerInput::kTeacherSamples;
  if (teacher && input.header && input.header->controller != "teach")
    w.push_back(input.name + " was recorded under '" + input.header->controller +
                "', not by a teacher (shoal explore --teach): its actions are what the robot did, not sector labels");
  // A teacher's samples carry sector labels, not actions the robot took.
  std::span<const memory::SensorActionPair> taken = input.pairs;
  if (teacher) taken = {};
  for (auto& s : Completeness(set, mirrored, taken)) w.push_back(std::move(s));
  return w;
}

std::string FitnessName(Fitness f) {
  switch (f) {
    case Fitness::kFraction: return "share";
    case Fitness::kReward: return "reward";
    case Fitness::kPercentPerClass: return "per-class";
  }
  return "per-class";
}

Fitness ParseFitness(const std::string& name) {
  if (name == "share") return Fitness::kFraction;
  if (name == "per-class") return Fitness::kPercentPerClass;
  throw std::invalid_argument("fitness '" + name + "': expected per-class or share");
}

void RequireExamples(const LearnInput& input, const TrainingSet& set, const std::string& hint) {
  if (set.examples.empty())
    throw std::runtime_error(input.name + ": no training examples: the memory holds nothing this learner can use; " +
                             (hint.empty() ? std::string("explore longer") : hint));
}

nn::Provenance LearnedProvenance(const Learner& learner, const BuiltSet& built, const GrowParams& grow,
                                 const GrowResult& grown, bool mirrored) {
  std::ostringstream params;
  params << built.parameters << " fitness=" << FitnessName(grow.fitness) << " mirror=" << mirrored
         << " population=" << grow.ga.population << " generations=" << grow.ga.generations
         << " stall=" << grow.ga.stall_generations << " hidden=" << grow.hidden;
  if (grow.class_balance > 0) params << " balance=" << grow.class_balance;
  if (grow.restarts > 1) params << " restarts=" << grow.restarts;
  nn::Provenance prov;
  prov.learner = learner.name;
  prov.parameters = params.str();
  prov.seed = grow.ga.seed;
  prov.fitness = grown.score;
  prov.fitness_kind = grow.fitness == Fitness::kFraction  ? "share of examples right"
                      : grow.fitness == Fitness::kReward ? "predicted energy gain, 0 worst .. 1 best"
                                                          : "mean share right per action";
  if (grow.fitness == Fitness::kPercentPerClass && grow.class_balance > 0) {
    std::ostringstream kind;
    kind << "mean share right per action, the worst class weighted " << grow.class_balance;
    prov.fitness_kind = kind.str();
  }
  prov.version = 1;
  prov.created_utc = NowUtc();
  return prov;
}

Learned LearnFollower(const Learner& learner, const LearnInput& input, const LearnerParams& params,
                      const GrowParams& grow, ThreadPool& pool, const ga::ProgressFn& progress) {
  BuiltSet built = BuildSet(learner, input, params);
  RequireExamples(input, built.set, built.hint);
  GrowResult grown = GrowNetwork(built.set, grow, pool, progress);
  nn::Provenance prov = LearnedProvenance(learner, built, grow, grown, params.mirror);
  return Learned{std::move(built), std::move(grown), std::move(prov)};
}

Settings ParseSettings(const Learner& learner, const std::string& text, uint64_t seed) {
  Settings out;
  out.grow = learner.grow;
  out.grow.ga.seed = seed;
  std::istringstream in(text);
  std::string item;
  auto bad = [](const std::string& key, const std::string& why) {
    return std::invalid_argument("parameters: '" + key + "': " + why);
  };
  while (in >> item) {
    const size_t eq = item.find('=');
    const std::string key = item.substr(0, eq);
    const std::string value = eq == std::string::npos ? "" : item.substr(eq + 1);
    auto number = [&](bool integral) {
      char* end = nullptr;
      const double v = std::strtod(value.c_str(), &end);
      if (value.empty() || *end != '\0' || !std::isfinite(v) || (integral && v != std::floor(v)))
        throw bad(key, "expected " + std::string(integral ? "an integer" : "a number") + ", got '" + value + "'");
      return v;
    };
    auto count = [&](int lo) {
      const double v = number(true);
      if (v < lo || v > 1e6) throw bad(key, "expected " + std::to_string(lo) + "..1000000");
      return static_cast<int>(v);
    };
    if (key == "population") {
      out.grow.ga.population = count(2);
    } else if (key == "generations") {
      out.grow.ga.generations = count(1);
    } else if (key == "stall") {
      out.grow.ga.stall_generations = count(0);
    } else if (key == "hidden") {
      out.grow.hidden = count(1);
    } else if (key == "balance" || key == "restarts") {
      // The chapter-3 GA of ga-sim has neither; sensor prediction's and the
      // share fitness have no classes to weigh.
      if (learner.input == LearnerInput::kSimModel) throw bad(key, "not a setting of " + learner.name);
      const double v = number(key == "restarts");
      if (key == "restarts") {
        if (!(v >= 1 && v <= 64)) throw bad(key, "expected 1..64");
        out.grow.restarts = static_cast<int>(v);
      } else {
        if (!(v >= 0 && v <= 1)) throw bad(key, "expected 0 to 1");
        out.grow.class_balance = v;
      }
    } else if (key == "fitness") {
      if (out.grow.fitness == Fitness::kReward) throw bad(key, "sensor prediction's fitness is its own");
      out.grow.fitness = ParseFitness(value);
    } else {
      const LearnerOption* option = nullptr;
      bool negated = false;
      for (const LearnerOption& o : LearnerOptions()) {
        if (o.flag == "--" + key) option = &o;
        if (o.negation == "--" + key) option = &o, negated = true;
      }
      if (option == nullptr) throw bad(key, "not a setting of any learner (shoal learn --help)");
      if (!option->learners.empty() &&
          std::find(option->learners.begin(), option->learners.end(), learner.name) == option->learners.end())
        throw bad(key, "not a setting of " + learner.name + " (it is " + JoinNames(option->learners) + "'s)");
      double v = 1;
      if (option->kind != LearnerOption::Kind::kFlag) {
        v = number(option->kind == LearnerOption::Kind::kInt);
        // An integer the option's int cannot hold is no setting (fuzzing found step=-5e35).
        if (option->kind == LearnerOption::Kind::kInt && std::abs(v) > 2e9)
          throw bad(key, "expected an integer within +-2000000000, got '" + value + "'");
      } else if (!value.empty()) {
        if (value != "0" && value != "1") throw bad(key, "expected no value, 0 or 1");
        v = value == "1" ? 1 : 0;
      }
      option->set(out.params, negated ? 1 - v : v);
    }
  }
  if (learner.validate) learner.validate(out.params);
  if (out.grow.class_balance > 0 && out.grow.fitness != Fitness::kPercentPerClass)
    throw bad("balance", "weighs the classes of the per-class fitness only, not " + FitnessName(out.grow.fitness));
  out.grow.ga.Validate();
  return out;
}

}  // namespace shoal::learn
