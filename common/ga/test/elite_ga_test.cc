#include "common/ga/elite_ga.h"

#include <gtest/gtest.h>

#include <cmath>

namespace shoal::ga {
namespace {

// Distance of the weights to a target, plus noise drawn from the evaluation's stream.
double NoisySphere(const Genome& g, Rng& rng) {
  double s = 0;
  for (size_t i = 0; i < g.weights.size(); ++i) {
    const double d = g.weights[i] - (i % 2 ? 0.5 : -0.25);
    s += d * d;
  }
  for (auto t : g.genes) s += t == 2 ? 0.0 : 0.1;
  return s + 0.01 * rng.Uniform01();
}

EliteGaParams Params() {
  EliteGaParams p;
  p.population = 30;
  p.generations = 60;
  p.seed = 9;
  return p;
}

TEST(EliteGaTest, SameSeedSameResultWhateverTheThreadCount) {
  const EliteGa dut(Params(), 16, 4, 3);
  ThreadPool one(1), two(2), three(3);
  const GaResult a = dut.Run(NoisySphere, one);
  const GaResult b = dut.Run(NoisySphere, two);
  const GaResult c = dut.Run(NoisySphere, three);
  EXPECT_EQ(a.best, b.best);
  EXPECT_EQ(a.best, c.best);
  ASSERT_EQ(a.history.size(), c.history.size());
  for (size_t g = 0; g < a.history.size(); ++g) EXPECT_EQ(a.history[g].mean, c.history[g].mean);
}

TEST(EliteGaTest, DifferentSeedsDiffer) {
  EliteGaParams p = Params();
  ThreadPool pool(1);
  const GaResult a = EliteGa(p, 16, 4, 3).Run(NoisySphere, pool);
  p.seed = 10;
  const GaResult b = EliteGa(p, 16, 4, 3).Run(NoisySphere, pool);
  EXPECT_NE(a.best, b.best);
}

TEST(EliteGaTest, ImprovesAndElitesSurvive) {
  const EliteGa dut(Params(), 16, 4, 3);
  ThreadPool pool(2);
  const GaResult r = dut.Run(NoisySphere, pool);
  EXPECT_EQ(r.history.size(), 60u);
  EXPECT_LT(r.history.back().best, 0.2 * r.history.front().best);
  // The elite is carried unchanged, so the best can only get worse by the noise (< 0.01).
  for (size_t g = 1; g < r.history.size(); ++g) EXPECT_LE(r.history[g].best, r.history[g - 1].best + 0.0101);
  for (auto t : r.best.genes) EXPECT_EQ(t, 2);
  for (double w : r.best.weights) {
    EXPECT_GE(w, -1.0);
    EXPECT_LE(w, 1.0);
  }
  EXPECT_EQ(r.evaluations, 60u * 30u);
}

TEST(EliteGaTest, StopsAfterStallGenerations) {
  EliteGaParams p = Params();
  p.generations = 500;
  p.stall_generations = 5;
  const EliteGa dut(p, 4, 0, 1);
  ThreadPool pool(1);
  // Constant fitness never improves after generation 0.
  const GaResult r = dut.Run([](const Genome&, Rng&) { return 1.0; }, pool);
  EXPECT_TRUE(r.stalled);
  EXPECT_EQ(r.history.size(), 6u);
}

TEST(EliteGaTest, SeedGenomeIsEvaluatedFirst) {
  EliteGaParams p = Params();
  p.generations = 1;
  const EliteGa dut(p, 16, 4, 3);
  Genome perfect;
  for (int i = 0; i < 16; ++i) perfect.weights.push_back(i % 2 ? 0.5 : -0.25);
  perfect.genes.assign(4, 2);
  ThreadPool pool(1);
  const GaResult r = dut.Run(NoisySphere, pool, perfect);
  EXPECT_EQ(r.best, perfect);
}

TEST(EliteGaTest, MaximizeRanksHighestFirst) {
  EliteGaParams p = Params();
  p.minimize = false;
  p.generations = 40;
  ThreadPool pool(1);
  const GaResult r = EliteGa(p, 8, 0, 1).Run([](const Genome& g, Rng&) { return g.weights[0]; }, pool);
  EXPECT_GT(r.best.weights[0], 0.95);
}

TEST(EliteGaTest, RejectsOutOfRangeParameters) {
  EliteGaParams p = Params();
  p.population = 1;
  EXPECT_THROW(EliteGa(p, 4, 0, 1), std::invalid_argument);
  p = Params();
  p.elite_fraction = 1.0;
  EXPECT_THROW(EliteGa(p, 4, 0, 1), std::invalid_argument);
  p.elite_fraction = 0.0;
  EXPECT_THROW(EliteGa(p, 4, 0, 1), std::invalid_argument);
  p = Params();
  p.mutation_rate = 1.5;
  EXPECT_THROW(EliteGa(p, 4, 0, 1), std::invalid_argument);
}

}  // namespace
}  // namespace shoal::ga
