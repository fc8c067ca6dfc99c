#include "common/control/classic_logic.h"

#include <gtest/gtest.h>

namespace shoal::control {
namespace {

const BodyLimits kBody{1.8, 0.06};

TEST(ClassicLogicTest, StopsWhenVeryLoud) {
  ClassicLogicController dut({}, kBody);
  const sim::Action a = dut.Act({2.0, 1.5});
  EXPECT_EQ(a.speed, 0.0);
  EXPECT_EQ(a.turn, 0.0);
}

TEST(ClassicLogicTest, StraightInsideTheOnCenterZone) {
  ClassicLogicController dut({}, kBody);
  const sim::Action a = dut.Act({0.50, 0.45});  // 10 % apart < 20 %
  EXPECT_EQ(a.turn, 0.0);
  EXPECT_EQ(a.speed, 1.8);
}

TEST(ClassicLogicTest, TurnsTowardTheLouderEar) {
  ClassicLogicController dut({}, kBody);
  EXPECT_EQ(dut.Act({0.5, 0.2}).turn, 0.06);
  EXPECT_EQ(dut.Act({0.2, 0.5}).turn, -0.06);
}

TEST(ClassicLogicTest, RejectsBadZone) {
  ClassicLogicParams p;
  p.on_center = 1.5;
  EXPECT_THROW(ClassicLogicController(p, kBody), std::invalid_argument);
}

}  // namespace
}  // namespace shoal::control
