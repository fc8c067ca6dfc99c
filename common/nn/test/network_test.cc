#include "common/nn/network.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace shoal::nn {
namespace {

// The dissertation's appendix network: 2-4-2, all hidden nodes discrete.
Network AppendixNetwork() {
  NetworkShape s;
  s.input_max = 10;
  return Network(s,
                 {-0.804, 0.343, -0.279, 0.497, 0.965, -0.719, 0.511, 0.321,  // input -> hidden
                  0.640, -0.010, -0.908, 0.852, -0.396, -0.555, 0.440, 0.247},  // hidden -> output
                 {TransferFunction::kDiscrete, TransferFunction::kDiscrete, TransferFunction::kDiscrete,
                  TransferFunction::kDiscrete});
}

TEST(NetworkTest, ForwardMatchesHandComputation) {
  const Network dut = AppendixNetwork();
  // x = (1, 2): hidden pre-activations -0.118, 0.715, -0.473, 1.153 -> (-1, 1, -1, 1).
  const double x[2] = {1.0, 2.0};
  double y[2];
  dut.Forward(x, y);
  EXPECT_NEAR(y[0], std::clamp(-0.640 - 0.010 + 0.908 + 0.852, -1.0, 1.0), 1e-12);  // 1.11 clamps to 1
  EXPECT_NEAR(y[1], 0.396 - 0.555 - 0.440 + 0.247, 1e-12);
}

TEST(NetworkTest, TransferFunctionsPerNode) {
  NetworkShape s;
  s.inputs = 1;
  s.hidden = 3;
  s.outputs = 3;
  s.output_min = -10;
  s.output_max = 10;
  s.input_min = -10;
  s.input_max = 10;
  // Output o reads hidden node o only.
  const Network dut(s, {1, 1, 1, 1, 0, 0, 0, 1, 0, 0, 0, 1},
                    {TransferFunction::kDiscrete, TransferFunction::kLinear, TransferFunction::kSigmoid});
  const double x[1] = {-0.5};
  double y[3];
  dut.Forward(x, y);
  EXPECT_EQ(y[0], -1.0);
  EXPECT_DOUBLE_EQ(y[1], -0.5);
  EXPECT_DOUBLE_EQ(y[2], 1.0 / (1.0 + std::exp(0.5)));
  const double zero[1] = {0.0};
  dut.Forward(zero, y);
  EXPECT_EQ(y[0], -1.0) << "discrete: x > 0 -> 1, otherwise -1";
}

TEST(NetworkTest, InputsAndOutputsAreClamped) {
  NetworkShape s;
  s.inputs = 1;
  s.hidden = 1;
  s.outputs = 1;
  s.input_min = 0;
  s.input_max = 2;
  s.output_min = -0.5;
  s.output_max = 0.5;
  const Network dut(s, {1.0, 1.0}, {TransferFunction::kLinear});
  double y[1];
  const double big[1] = {100.0}, neg[1] = {-3.0}, mid[1] = {0.25};
  dut.Forward(big, y);
  EXPECT_EQ(y[0], 0.5);
  dut.Forward(neg, y);
  EXPECT_EQ(y[0], 0.0) << "input clamped to 0 first";
  dut.Forward(mid, y);
  EXPECT_EQ(y[0], 0.25);
}

TEST(NetworkTest, WinnerTakeAllPicksLargest) {
  NetworkShape s;
  s.inputs = 2;
  s.hidden = 2;
  s.outputs = 3;
  s.output_kind = OutputKind::kWinnerTakeAll;
  // hidden = (L, R) linear; outputs: left = L - R, straight = 0.1, right = R - L.
  const Network dut(s, {1, 0, 0, 1, 1, -1, 0, 0, -1, 1},
                    {TransferFunction::kLinear, TransferFunction::kLinear});
  (void)dut;
  NetworkShape s2 = s;
  s2.hidden = 3;
  // third hidden node discrete on L+R > 0 gives a constant 1 for the straight output.
  const Network wta(s2, {1, 0, 0, 1, 1, 1, 1, -1, 0, 0, 0, 0.1, -1, 1, 0},
                    {TransferFunction::kLinear, TransferFunction::kLinear, TransferFunction::kDiscrete});
  const double left_louder[2] = {1.0, 0.2}, even[2] = {0.5, 0.5}, right_louder[2] = {0.2, 1.0};
  EXPECT_EQ(wta.Decide(left_louder), 0);
  EXPECT_EQ(wta.Decide(even), 1);
  EXPECT_EQ(wta.Decide(right_louder), 2);
}

TEST(NetworkTest, RejectsBadShapesAndValues) {
  NetworkShape s;
  EXPECT_THROW(Network(s, std::vector<double>(15, 0.0), std::vector<TransferFunction>(4)), std::invalid_argument);
  EXPECT_THROW(Network(s, std::vector<double>(16, 0.0), std::vector<TransferFunction>(3)), std::invalid_argument);
  std::vector<double> w(16, 0.0);
  w[3] = NAN;
  EXPECT_THROW(Network(s, w, std::vector<TransferFunction>(4)), std::invalid_argument);
  s.history = 3;  // 2 inputs cannot hold 3 readings
  EXPECT_THROW(s.Validate(), std::invalid_argument);
}

// Two networks that differ only in how they read or answer are not the same
// network: a robot must not take one for the other.
TEST(NetworkTest, EqualityComparesEveryFieldOfTheShape) {
  Rng rng(7);
  NetworkShape base;
  base.inputs = 4;
  base.history = 2;
  const Network a = Network::Random(base, rng);
  auto with = [&](auto change) {
    NetworkShape s = base;
    change(s);
    return Network(s, a.weights(), a.transfer());
  };
  EXPECT_TRUE(with([](NetworkShape&) {}) == a);
  EXPECT_FALSE(with([](NetworkShape& s) { s.output_kind = OutputKind::kWinnerTakeAll; }) == a);
  EXPECT_FALSE(with([](NetworkShape& s) { s.history = 1; }) == a);
  EXPECT_FALSE(with([](NetworkShape& s) { s.input_transform = InputTransform::kRelative; }) == a);
  EXPECT_FALSE(with([](NetworkShape& s) { s.input_min = -1; }) == a);
  EXPECT_FALSE(with([](NetworkShape& s) { s.input_max = 5; }) == a);
  EXPECT_FALSE(with([](NetworkShape& s) { s.output_min = -2; }) == a);
  EXPECT_FALSE(with([](NetworkShape& s) { s.output_max = 2; }) == a);
}

TEST(NetworkTest, RandomIsDeterministicAndInRange) {
  Rng a(5), b(5);
  const Network x = Network::Random(NetworkShape{}, a);
  const Network y = Network::Random(NetworkShape{}, b);
  EXPECT_TRUE(x == y);
  for (double w : x.weights()) {
    EXPECT_GE(w, -1.0);
    EXPECT_LE(w, 1.0);
  }
}

TEST(InputWindowTest, KeepsLastKReadingsOldestFirst) {
  InputWindow dut(2, 3);
  const double r1[2] = {1, 2}, r2[2] = {3, 4}, r3[2] = {5, 6}, r4[2] = {7, 8};
  dut.Push(r1);
  EXPECT_EQ(std::vector<double>(dut.inputs().begin(), dut.inputs().end()), (std::vector<double>{1, 2, 1, 2, 1, 2}));
  dut.Push(r2);
  dut.Push(r3);
  dut.Push(r4);
  EXPECT_EQ(std::vector<double>(dut.inputs().begin(), dut.inputs().end()), (std::vector<double>{3, 4, 5, 6, 7, 8}));
  dut.Reset();
  dut.Push(r1);
  EXPECT_EQ(dut.inputs()[4], 1);
}

// Small nets take an unrolled pass; it must be the general loops' arithmetic
// exactly (same sums in the same order), or networks would act differently
// by size.
TEST(NetworkTest, UnrolledPassMatchesTheGeneralLoops) {
  Rng r(21);
  for (int inputs : {1, 2, 3, 6, 8, 9}) {
    for (int hidden : {1, 4, 8, 9}) {
      for (int outputs : {2, 3, 4}) {
        NetworkShape shape;
        shape.inputs = inputs;
        shape.hidden = hidden;
        shape.outputs = outputs;
        const Network net = Network::Random(shape, r);
        std::vector<double> x(inputs);
        for (auto& v : x) v = r.Uniform(-1.0, 5.0);  // some outside the clamp
        std::vector<double> y(outputs);
        net.Forward(x, y);
        const auto& w = net.weights();
        std::vector<double> h(hidden);
        for (int j = 0; j < hidden; ++j) {
          double a = 0;
          for (int i = 0; i < inputs; ++i) a += w[j * inputs + i] * std::clamp(x[i], shape.input_min, shape.input_max);
          switch (net.transfer()[j]) {
            case TransferFunction::kDiscrete: a = a > 0.0 ? 1.0 : -1.0; break;
            case TransferFunction::kLinear: break;
            case TransferFunction::kSigmoid: a = 1.0 / (1.0 + std::exp(-a)); break;
          }
          h[j] = a;
        }
        for (int o = 0; o < outputs; ++o) {
          double a = 0;
          for (int j = 0; j < hidden; ++j) a += w[inputs * hidden + o * hidden + j] * h[j];
          EXPECT_EQ(y[o], std::clamp(a, shape.output_min, shape.output_max))
              << inputs << "-" << hidden << "-" << outputs << " output " << o;
        }
      }
    }
  }
}

// ForwardMany is the GA's lanes' forward pass: every network's outputs must be
// its own Forward's, bit for bit, for unrolled small shapes and general ones.
TEST(NetworkTest, ForwardManyGivesEachNetworksForward) {
  Rng r(21);
  for (int inputs : {2, 3, 12}) {
    for (int hidden : {1, 4, 9}) {
      for (int outputs : {2, 3, 5}) {
        NetworkShape shape;
        shape.inputs = inputs;
        shape.hidden = hidden;
        shape.outputs = outputs;
        std::vector<Network> nets;
        for (int k = 0; k < 7; ++k) nets.push_back(Network::Random(shape, r));
        std::vector<const Network*> view;
        for (const Network& n : nets) view.push_back(&n);
        std::vector<double> x(nets.size() * static_cast<size_t>(inputs)), y(nets.size() * static_cast<size_t>(outputs));
        for (auto& v : x) v = r.Uniform(-1.0, 5.0);
        Network::ForwardMany(view, x, y);
        for (size_t k = 0; k < nets.size(); ++k) {
          std::vector<double> one(static_cast<size_t>(outputs));
          nets[k].Forward(std::span<const double>(x).subspan(k * static_cast<size_t>(inputs), static_cast<size_t>(inputs)), one);
          for (int o = 0; o < outputs; ++o)
            EXPECT_EQ(y[k * static_cast<size_t>(outputs) + static_cast<size_t>(o)], one[static_cast<size_t>(o)])
                << inputs << "-" << hidden << "-" << outputs << " net " << k << " output " << o;
        }
      }
    }
  }
}

// Input vector k of n stored input-major, as DecideMany reads them.
std::vector<double> InputVector(const std::vector<double>& columns, int inputs, size_t n, size_t k) {
  std::vector<double> one(static_cast<size_t>(inputs));
  for (int i = 0; i < inputs; ++i) one[static_cast<size_t>(i)] = columns[static_cast<size_t>(i) * n + k];
  return one;
}

// A learner's fitness decides a whole training set with DecideMany: it must
// choose exactly as Decide does, input vector by input vector, for small nets
// (the unrolled and looped paths), large ones, and blocks with a short tail.
TEST(NetworkTest, DecideManyChoosesAsDecideDoesForEveryInput) {
  Rng r(33);
  for (int inputs : {2, 18, 40}) {
    for (int hidden : {1, 4, 8}) {
      for (size_t n : {size_t{0}, size_t{1}, size_t{63}, size_t{64}, size_t{200}}) {
        NetworkShape shape;
        shape.inputs = inputs;
        shape.hidden = hidden;
        shape.outputs = 3;
        shape.output_kind = OutputKind::kWinnerTakeAll;
        shape.output_max = 0.2;  // outputs often clamp, so ties must go to the lowest index as in Decide
        const Network net = Network::Random(shape, r);
        std::vector<double> columns(static_cast<size_t>(inputs) * n);  // input-major
        for (auto& v : columns) v = r.Uniform(-1.0, 5.0);
        std::vector<double> clamped = columns;
        ClampInputs(shape, clamped);
        std::vector<int> many(n);
        net.DecideMany(clamped, n, many);
        int ties = 0;
        for (size_t k = 0; k < n; ++k) {
          const std::vector<double> one = InputVector(columns, inputs, n, k);
          std::vector<double> y(3);
          net.Forward(one, y);
          ties += std::count(y.begin(), y.end(), shape.output_max) > 1;
          EXPECT_EQ(many[k], net.Decide(one)) << inputs << "-" << hidden << "-3, input vector " << k << " of " << n;
        }
        if (hidden == 8 && n == 200) {
          EXPECT_GT(ties, 0) << "the clamp should make some ties at the top";
        }
      }
    }
  }
}

// Random nets almost never bring two outputs within rounding of each other,
// so the test above would pass with the sums in another order. Here the two
// outputs are the same products summed in different orders (hidden node
// j + h/2 sums node j's input products, from mirrored input halves, in
// another order; output 1 takes node j's weight for node j + h/2 and the
// other way round), so which output wins is decided by rounding alone: any
// other order of summing, or a fused multiply-add, flips many choices.
TEST(NetworkTest, DecideManySumsInDecidesOrder) {
  Rng r(34);
  for (int inputs : {4, 40}) {  // 40 x 8 > 256: Forward sums that layer through Eigen
    const int hidden = 8, half_in = inputs / 2, half_h = hidden / 2;
    NetworkShape shape;
    shape.inputs = inputs;
    shape.hidden = hidden;
    shape.outputs = 2;
    shape.output_kind = OutputKind::kWinnerTakeAll;
    shape.input_max = 1e6;
    shape.output_min = -1e300;
    shape.output_max = 1e300;
    std::vector<double> w(static_cast<size_t>(shape.weight_count()));
    for (int j = 0; j < half_h; ++j)
      for (int i = 0; i < inputs; ++i) {
        const double v = r.Uniform(-1.0, 1.0) * std::pow(10.0, r.Uniform(-3.0, 3.0));
        w[static_cast<size_t>(j * inputs + i)] = v;
        w[static_cast<size_t>((j + half_h) * inputs + (i + half_in) % inputs)] = v;
      }
    double* w2 = w.data() + inputs * hidden;
    for (int j = 0; j < half_h; ++j) {
      const double a = r.Uniform(-1.0, 1.0) * std::pow(10.0, r.Uniform(-3.0, 3.0));
      const double b = r.Uniform(-1.0, 1.0) * std::pow(10.0, r.Uniform(-3.0, 3.0));
      w2[j] = a, w2[j + half_h] = b;            // output 0
      w2[hidden + j] = b, w2[hidden + j + half_h] = a;  // output 1: the same products, in another order
    }
    const Network net(shape, w, std::vector<TransferFunction>(static_cast<size_t>(hidden), TransferFunction::kLinear));
    const size_t n = 500;
    std::vector<double> columns(static_cast<size_t>(inputs) * n);
    for (size_t k = 0; k < n; ++k)
      for (int i = 0; i < half_in; ++i) {
        const double v = r.Uniform(0.0, 1.0) * std::pow(10.0, r.Uniform(-3.0, 3.0));
        columns[static_cast<size_t>(i) * n + k] = columns[static_cast<size_t>(i + half_in) * n + k] = v;
      }
    std::vector<int> many(n);
    net.DecideMany(columns, n, many);
    int ones = 0;
    for (size_t k = 0; k < n; ++k) {
      const std::vector<double> one = InputVector(columns, inputs, n, k);
      const int d = net.Decide(one);
      ones += d;
      EXPECT_EQ(many[k], d) << inputs << " inputs, input vector " << k;
    }
    // Rounding must decide both ways often, or the test could not fail.
    EXPECT_GT(ones, 50) << inputs << " inputs";
    EXPECT_LT(ones, 450) << inputs << " inputs";
  }
}

}  // namespace
}  // namespace shoal::nn
