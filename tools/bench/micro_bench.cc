// Micro-benchmarks of the inner loops, on Google Benchmark: a GA generation
// of the chapter-3 follower task, a network's forward pass, a world step, a
// listener update, and each learner's training-set building. `shoal bench`
// keeps the whole-job tables; these time one step each, for comparing a
// change against the code before it (--benchmark_repetitions=N, medians).
// Benchmarks print figures and never fail on timing.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "common/acoustics/listener.h"
#include "common/base/parallel.h"
#include "common/base/rng.h"
#include "common/control/explorers.h"
#include "common/evaluate/explore.h"
#include "common/learn/registry.h"
#include "common/nn/network.h"
#include "common/sim/world.h"
#include "common/train/sim_task.h"

namespace shoal {
namespace {

// One generation of the chapter-3 GA (population 30, each individual tested
// as train-sim does, on one thread): the unit the dissertation's hours went into.
void BM_GaGeneration(benchmark::State& state) {
  train::TrainParams p;
  p.ga.population = static_cast<int>(state.range(0));
  p.ga.generations = 1;
  p.ga.stall_generations = 0;
  ThreadPool one(1);
  for (auto _ : state) benchmark::DoNotOptimize(train::GrowController(p, one).ga.evaluations);
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_GaGeneration)->Arg(30)->Unit(benchmark::kMillisecond);

// A forward pass of the follower shapes: the chapter-3 net (2-4-2,
// continuous) and a learned principle-parts net (18-4-3, winner-take-all).
void BM_NetworkForward(benchmark::State& state) {
  nn::NetworkShape s;
  s.inputs = static_cast<int>(state.range(0));
  s.outputs = static_cast<int>(state.range(1));
  s.history = s.inputs / 2;
  Rng rng(1);
  const nn::Network net = nn::Network::Random(s, rng);
  std::vector<double> x(static_cast<size_t>(s.inputs), 0.5), y(static_cast<size_t>(s.outputs));
  for (auto _ : state) {
    net.Forward(x, y);
    benchmark::DoNotOptimize(y.data());
    x[0] += 1e-9;  // a new input each pass
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_NetworkForward)->Args({2, 2})->Args({18, 3});

// One world step of N robots in a line with collisions on.
void BM_WorldStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::vector<sim::RobotState> robots(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) robots[static_cast<size_t>(i)] = {{0, -1.5 * i}, 0, 1.0};
  sim::SimParams p;
  sim::World world(p, robots);
  std::vector<sim::Action> actions(static_cast<size_t>(n), sim::Action{0.001, 1.0});
  for (auto _ : state) world.Step(actions);
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_WorldStep)->Arg(10)->Arg(100)->Arg(1000);

// One listener update: a hop of two-channel audio through the FFT and the
// band powers of a 10-robot band plan.
void BM_ListenerUpdate(benchmark::State& state) {
  acoustics::ListenerParams lp;
  std::vector<acoustics::Band> bands;
  for (int i = 0; i < 10; ++i) bands.push_back({300.0 + 350 * i, 500.0 + 350 * i});
  acoustics::Listener listener(lp, bands);
  const size_t hop = static_cast<size_t>(listener.hop());
  std::vector<float> left(hop), right(hop);
  for (size_t i = 0; i < hop; ++i) {
    left[i] = static_cast<float>(0.3 * std::sin(0.3 * static_cast<double>(i)));
    right[i] = static_cast<float>(0.2 * std::sin(0.31 * static_cast<double>(i)));
  }
  int updates = 0;
  for (auto _ : state) listener.Push(left, right, [&](const acoustics::ListenerUpdate&) { ++updates; });
  benchmark::DoNotOptimize(updates);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ListenerUpdate);

const std::vector<memory::SensorActionPair>& Memory2000() {
  static const auto m = evaluate::PurposefulMemory(40);  // 2 000 pairs at 50 Hz
  return m;
}

// Each memory learner's training set from a 2 000-pair memory, at its defaults.
void BM_LearnerSet(benchmark::State& state, const std::string& name) {
  const learn::Learner& l = learn::FindLearner(name);
  const auto& m = Memory2000();
  size_t examples = 0;
  for (auto _ : state) examples = learn::BuildSet(l, {m}, {}).set.examples.size();
  state.counters["examples"] = static_cast<double>(examples);
}

int RegisterLearners() {
  for (const std::string& name : learn::LearnerNames(learn::LearnerInput::kMemory))
    benchmark::RegisterBenchmark(("BM_LearnerSet/" + name).c_str(), BM_LearnerSet, name)->Unit(benchmark::kMillisecond);
  return 0;
}
const int kLearners = RegisterLearners();

}  // namespace
}  // namespace shoal

BENCHMARK_MAIN();
