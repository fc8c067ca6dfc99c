// The GA's follow tests stepped across SIMD vectors: one test per vector
// lane, 2, 4 or 8 lanes by instruction set, each lane refilled with the next
// network of the batch as soon as its tests end. The scalar lanes of
// sim_task.cc overlap the dependent chains of several tests; this goes
// further and does each step's arithmetic for all lanes in one instruction.
//
// The arithmetic is the scalar lanes' with inline turns (shoal::SinCos), in
// the same order, with one exception: a sigmoid node's exp is an inline
// polynomial (Taylor after a reduction by ln 2; libm's is an opaque call, and
// differs by CPU). A batch of networks without sigmoid nodes
// therefore scores exactly as the scalar lanes with inline turns do; with
// them, within rounding that can grow over a test. Only IEEE additions,
// multiplications, divisions, square roots and compares are used, never a
// fused multiply-add, so every instruction set gives the same bits.
//
// Internal to common/train: sim_task.cc calls it for LaneStepping::kVector.
#pragma once

#include <span>

#include "common/base/rng.h"
#include "common/nn/network.h"
#include "common/sim/world.h"
#include "common/train/sim_task.h"

namespace shoal::train {

// The widest instruction set this CPU runs that this build has a kernel for
// (never kBest); kBest resolves to it wherever a LaneIsa is taken.
LaneIsa BestLaneIsa();
bool LaneIsaSupported(LaneIsa isa);
const char* LaneIsaName(LaneIsa isa);
int LaneWidth(LaneIsa isa);  // lanes per vector: 2, 4, 8

// A test's random start, drawn in this order however the test is stepped.
struct TestStart {
  sim::RobotState leader, follower;
  int steps = 0;
};
TestStart DrawStart(const TaskParams& p, Rng& rng);

// True when StepVectorLanes takes these: a follow task of Batchable
// networks that share one shape, of at most 16 hidden nodes.
bool VectorStepable(std::span<const nn::Network* const> nets, const TaskParams& p);

// Scores nets[i] with rngs[i] into scores[i] (mean over p.tests tests), as
// EvaluateNetworks does, on p.lane_isa's kernel; each rng is left where the
// scalar lanes leave it.
void StepVectorLanes(std::span<const nn::Network* const> nets, const TaskParams& p, std::span<Rng> rngs,
                     std::span<double> scores);

}  // namespace shoal::train
