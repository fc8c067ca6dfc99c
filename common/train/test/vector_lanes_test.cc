#include "common/train/vector_lanes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>
#include <utility>
#include <vector>

namespace shoal::train {
namespace {

// Random networks of one shape; without sigmoid nodes when `sigmoid` is
// false (their hidden nodes then only compare and pass on, the exact part).
std::vector<nn::Network> Nets(int count, int inputs, bool sigmoid, uint64_t seed, int hidden = 4) {
  nn::NetworkShape shape;
  shape.inputs = inputs;
  shape.hidden = hidden;
  Rng r(seed);
  std::vector<nn::Network> nets;
  for (int i = 0; i < count; ++i) {
    nn::Network n = nn::Network::Random(shape, r);
    if (!sigmoid) {
      std::vector<nn::TransferFunction> t(n.transfer().begin(), n.transfer().end());
      for (auto& f : t)
        if (f == nn::TransferFunction::kSigmoid) f = (i % 2) ? nn::TransferFunction::kLinear : nn::TransferFunction::kDiscrete;
      n = nn::Network(shape, n.weights(), std::move(t));
    }
    nets.push_back(std::move(n));
  }
  return nets;
}

struct Scored {
  std::vector<double> scores;
  std::vector<uint64_t> next_draws;  // each rng's next draw after scoring
};

Scored Score(const std::vector<nn::Network>& nets, const TaskParams& p) {
  std::vector<const nn::Network*> lanes;
  std::vector<Rng> rngs;
  for (size_t i = 0; i < nets.size(); ++i) {
    lanes.push_back(&nets[i]);
    rngs.push_back(Rng::Derive(21, 0, i));
  }
  Scored s;
  s.scores.resize(nets.size());
  EvaluateNetworks(lanes, p, rngs, s.scores);
  for (Rng& r : rngs) s.next_draws.push_back(r.NextU64());
  return s;
}

TaskParams Uneven(double noise) {
  TaskParams p;
  p.sim.sensor_noise = noise;
  p.tests = 2;
  p.min_steps = 50;
  p.max_steps = 400;  // lanes end at different steps and take the next network
  return p;
}

std::vector<LaneIsa> Supported() {
  std::vector<LaneIsa> isas;
  for (LaneIsa isa : {LaneIsa::kGeneric, LaneIsa::kAvx2, LaneIsa::kAvx512})
    if (LaneIsaSupported(isa)) isas.push_back(isa);
  return isas;
}

// More networks than any kernel has lanes, so lanes are refilled; every
// instruction set must give the scalar lanes' bits, scores and generator
// positions alike. Hidden 4: the kernels built for the GA's shapes; 6 and 16:
// the one that reads the shape at run time.
// With a distance band (keep_distance) too: its cost is added in the same order.
TEST(VectorLanesTest, WithoutSigmoidNodesEverySetMatchesTheScalarLanesBitForBit) {
  for (double noise : {0.0, 0.05}) {
    for (auto [inputs, hidden] : std::initializer_list<std::pair<int, int>>{{2, 4}, {3, 4}, {2, 6}, {3, 16}}) {
     for (double keep : {0.0, 1.3}) {
      const std::vector<nn::Network> nets = Nets(37, inputs, false, 3, hidden);
      TaskParams scalar = Uneven(noise);
      scalar.keep_distance = keep;
      scalar.stepping = LaneStepping::kInlineTurns;
      const Scored want = Score(nets, scalar);
      for (LaneIsa isa : Supported()) {
        TaskParams v = Uneven(noise);
        v.keep_distance = keep;
        v.lane_isa = isa;
        const Scored got = Score(nets, v);
        for (size_t i = 0; i < nets.size(); ++i) {
          EXPECT_EQ(got.scores[i], want.scores[i]) << LaneIsaName(isa) << " noise " << noise << " keep " << keep
                                                   << " shape " << inputs << "-" << hidden << " net " << i;
          EXPECT_EQ(got.next_draws[i], want.next_draws[i]) << LaneIsaName(isa) << " net " << i;
        }
      }
     }
    }
  }
}

// A sigmoid's exp is the kernel's own, within 2 units in the last place of
// libm's: scores agree with the scalar lanes to rounding, and every set
// gives the same bits as every other.
TEST(VectorLanesTest, WithSigmoidNodesScoresAgreeToRoundingAndAcrossSets) {
  const std::vector<nn::Network> nets = Nets(40, 2, true, 5);
  TaskParams scalar = Uneven(0.02);
  scalar.stepping = LaneStepping::kInlineTurns;
  const Scored want = Score(nets, scalar);
  std::vector<Scored> per_isa;
  for (LaneIsa isa : Supported()) {
    TaskParams v = Uneven(0.02);
    v.lane_isa = isa;
    per_isa.push_back(Score(nets, v));
  }
  int exact = 0;
  for (size_t i = 0; i < nets.size(); ++i) {
    // 1e-9 is what these seeds show (most differences are a few units in the
    // last place), not a bound: a discrete node near zero can amplify one.
    EXPECT_NEAR(per_isa[0].scores[i], want.scores[i], 1e-9 * want.scores[i]) << "net " << i;
    EXPECT_EQ(per_isa[0].next_draws[i], want.next_draws[i]) << "net " << i;
    exact += per_isa[0].scores[i] == want.scores[i];
    for (const Scored& other : per_isa) EXPECT_EQ(other.scores[i], per_isa[0].scores[i]) << "net " << i;
  }
  EXPECT_GT(exact, 0);
}

TEST(VectorLanesTest, TakesOnlyFollowTestsOfOneSmallShape) {
  const std::vector<nn::Network> two = Nets(3, 2, true, 1), three = Nets(3, 3, true, 1);
  std::vector<const nn::Network*> same = {&two[0], &two[1], &two[2]}, mixed = {&two[0], &three[0]};
  TaskParams p;
  EXPECT_TRUE(VectorStepable(same, p));
  EXPECT_FALSE(VectorStepable(mixed, p));
  TaskParams seek = p;
  seek.task = Task::kSeek;
  EXPECT_FALSE(VectorStepable(same, seek));
  nn::NetworkShape big;
  big.hidden = 17;
  Rng r(2);
  const nn::Network wide = nn::Network::Random(big, r);
  const nn::Network* one[1] = {&wide};
  EXPECT_FALSE(VectorStepable(one, p));
  // ... and the scalar lanes take those, with the same scores.
  TaskParams scalar = p;
  scalar.stepping = LaneStepping::kInlineTurns;
  Rng a(4), b(4);
  EXPECT_EQ(EvaluateNetwork(wide, p, a), EvaluateNetwork(wide, scalar, b));
}

TEST(VectorLanesTest, AGrownNetworkIsTheSameOnEverySetAndThreadCount) {
  TrainParams p;
  p.ga.population = 30;
  p.ga.generations = 8;
  p.ga.seed = 12;
  ThreadPool one(1), two(2);
  const TrainResult base = GrowController(p, one);
  EXPECT_TRUE(GrowController(p, two).best == base.best);
  for (LaneIsa isa : Supported()) {
    p.task.lane_isa = isa;
    const TrainResult r = GrowController(p, one);
    EXPECT_TRUE(r.best == base.best) << LaneIsaName(isa);
    EXPECT_EQ(r.ga.history.back().mean, base.ga.history.back().mean) << LaneIsaName(isa);
  }
}

TEST(VectorLanesTest, RefusesASetThisCpuDoesNotRun) {
  for (LaneIsa isa : {LaneIsa::kAvx2, LaneIsa::kAvx512}) {
    if (LaneIsaSupported(isa)) continue;
    const std::vector<nn::Network> nets = Nets(2, 2, true, 1);
    TaskParams p;
    p.lane_isa = isa;
    EXPECT_THROW(Score(nets, p), std::invalid_argument);
  }
  EXPECT_TRUE(LaneIsaSupported(BestLaneIsa()));
  EXPECT_NE(BestLaneIsa(), LaneIsa::kBest);
}

}  // namespace
}  // namespace shoal::train
