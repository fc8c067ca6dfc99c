#include "common/control/network_controller.h"

#include <gtest/gtest.h>

namespace shoal::control {
namespace {

const BodyLimits kBody{1.8, 0.06};

TEST(NetworkControllerTest, ContinuousOutputsBecomeTurnAndSpeed) {
  nn::NetworkShape s;
  s.hidden = 2;
  // hidden0 = L - R (linear), hidden1 = discrete(L + R) = 1; out0 = 10 * hidden0, out1 = hidden1.
  auto net = std::make_shared<const nn::Network>(
      s, std::vector<double>{1, -1, 1, 1, 10, 0, 0, 1},
      std::vector<nn::TransferFunction>{nn::TransferFunction::kLinear, nn::TransferFunction::kDiscrete});
  (void)net;
  // Weights must be in range for the GA but a network may hold any finite weight.
  NetworkController dut(net, kBody);
  const sim::Action left = dut.Act({1.0, 0.5});
  EXPECT_DOUBLE_EQ(left.turn, 0.06);   // out0 clamps to 1 -> full left turn
  EXPECT_DOUBLE_EQ(left.speed, 1.8);   // out1 = 1 -> top speed
  const sim::Action right = dut.Act({0.5, 0.55});
  EXPECT_NEAR(right.turn, -0.5 * 0.06, 1e-12);
}

TEST(NetworkControllerTest, RefusesNetworksThatDoNotFit) {
  Rng rng(1);
  nn::NetworkShape four_inputs;  // neither (L, R) nor (L, R, I)
  four_inputs.inputs = 4;
  EXPECT_THROW(NetworkController(std::make_shared<const nn::Network>(nn::Network::Random(four_inputs, rng)), kBody),
               std::invalid_argument);
  nn::NetworkShape with_intensity;
  with_intensity.inputs = 3;
  EXPECT_NO_THROW(
      NetworkController(std::make_shared<const nn::Network>(nn::Network::Random(with_intensity, rng)), kBody));
  nn::NetworkShape one_output;
  one_output.outputs = 1;
  EXPECT_THROW(NetworkController(std::make_shared<const nn::Network>(nn::Network::Random(one_output, rng)), kBody),
               std::invalid_argument);
}

TEST(NetworkControllerTest, NonReactiveNetworkSeesHistory) {
  nn::NetworkShape s;
  s.inputs = 4;
  s.history = 2;
  s.hidden = 1;
  // hidden = newest L - oldest L (linear); out0 = hidden, out1 = 0.
  auto net = std::make_shared<const nn::Network>(s, std::vector<double>{-1, 0, 1, 0, 1, 0},
                                                 std::vector<nn::TransferFunction>{nn::TransferFunction::kLinear});
  NetworkController dut(net, kBody);
  EXPECT_DOUBLE_EQ(dut.Act({0.5, 0.5}).turn, 0.0);
  EXPECT_NEAR(dut.Act({0.8, 0.5}).turn, 0.3 * 0.06, 1e-12);
  dut.Reset();
  EXPECT_DOUBLE_EQ(dut.Act({0.8, 0.5}).turn, 0.0);
}

// out0 (left) = L - R, out1 (straight) = 0, out2 (right) = R - L.
std::shared_ptr<const nn::Network> TowardTheLouderEar() {
  nn::NetworkShape s;
  s.hidden = 2;
  s.outputs = 3;
  s.output_kind = nn::OutputKind::kWinnerTakeAll;
  return std::make_shared<const nn::Network>(
      s, std::vector<double>{1, 0, 0, 1, 1, -1, 0, 0, -1, 1},
      std::vector<nn::TransferFunction>{nn::TransferFunction::kLinear, nn::TransferFunction::kLinear});
}

TEST(NetworkControllerTest, AMarginKeepsTheLastActionThroughNearTies) {
  const double turn = 5.0 * M_PI / 180.0;
  NetworkController plain(TowardTheLouderEar(), kBody);
  EXPECT_DOUBLE_EQ(plain.Act({0.5, 0.45}).turn, turn);
  EXPECT_DOUBLE_EQ(plain.Act({0.45, 0.475}).turn, -turn);  // right wins by 0.05: plain winner-take-all flips
  NetworkControllerParams p;
  p.switch_margin = 0.05;  // of the range 2: 0.1
  NetworkController dut(TowardTheLouderEar(), kBody, p);
  EXPECT_DOUBLE_EQ(dut.Act({0.5, 0.45}).turn, turn);
  EXPECT_DOUBLE_EQ(dut.Act({0.45, 0.475}).turn, turn);    // right beats left by 0.05 < 0.1: still left
  EXPECT_DOUBLE_EQ(dut.Act({0.4, 0.6}).turn, -turn);      // by 0.4: right
  EXPECT_DOUBLE_EQ(dut.Act({0.5, 0.49}).turn, -turn);     // left leads by 0.02: still right
  dut.Reset();                                            // a new run has no last action
  EXPECT_DOUBLE_EQ(dut.Act({0.5, 0.49}).turn, turn);
}

}  // namespace
}  // namespace shoal::control
