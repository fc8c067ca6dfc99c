#include "common/train/vector_lanes.h"

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include "common/base/check.h"
#include "common/control/controller.h"
#include "common/sim/autopilot.h"

// GCC compiles the kernel a second and third time for AVX2 and AVX-512 under
// `#pragma GCC target`, and the CPU picks one at run time, so one binary is
// fast on any x86-64 machine. Other compilers (clang for the fuzz build) and
// other CPUs get the generic kernel only.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define SHOAL_LANES_X86_ISAS 1
#endif

// The kernel passes vectors by value between its own inline functions, all
// compiled for one instruction set: GCC's note that their ABI depends on it
// concerns calls across sets, which never happen.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"

namespace shoal::train {
namespace {

// A GA's networks are small; larger ones take the scalar lanes.
constexpr int kMaxVectorHidden = 16;
constexpr int kMaxVectorWeights = 3 * kMaxVectorHidden + kMaxVectorHidden * 2;

struct LaneJob {
  std::span<const nn::Network* const> nets;
  const TaskParams* p;
  std::span<Rng> rngs;
  std::span<double> scores;
};

}  // namespace

namespace generic_lanes {
namespace {
#define SHOAL_LANES_W 2
#define SHOAL_LANES_G 8
#include "common/train/vector_lanes_kernel.inc"
#undef SHOAL_LANES_W
#undef SHOAL_LANES_G
}  // namespace
}  // namespace generic_lanes

#if SHOAL_LANES_X86_ISAS
#pragma GCC push_options
#pragma GCC target("avx2")
namespace avx2_lanes {
namespace {
#define SHOAL_LANES_W 4
#define SHOAL_LANES_G 8
#include "common/train/vector_lanes_kernel.inc"
#undef SHOAL_LANES_W
#undef SHOAL_LANES_G
}  // namespace
}  // namespace avx2_lanes
#pragma GCC pop_options

#pragma GCC push_options
#pragma GCC target("avx512f")
namespace avx512_lanes {
namespace {
#define SHOAL_LANES_W 8
#define SHOAL_LANES_G 4
#include "common/train/vector_lanes_kernel.inc"
#undef SHOAL_LANES_W
#undef SHOAL_LANES_G
}  // namespace
}  // namespace avx512_lanes
#pragma GCC pop_options
#endif

bool LaneIsaSupported(LaneIsa isa) {
  switch (isa) {
    case LaneIsa::kBest:
    case LaneIsa::kGeneric: return true;
#if SHOAL_LANES_X86_ISAS
    case LaneIsa::kAvx2: return __builtin_cpu_supports("avx2");
    case LaneIsa::kAvx512: return __builtin_cpu_supports("avx512f");
#else
    case LaneIsa::kAvx2:
    case LaneIsa::kAvx512: return false;
#endif
  }
  return false;
}

LaneIsa BestLaneIsa() {
  static const LaneIsa best = LaneIsaSupported(LaneIsa::kAvx512) ? LaneIsa::kAvx512
                              : LaneIsaSupported(LaneIsa::kAvx2) ? LaneIsa::kAvx2
                                                                 : LaneIsa::kGeneric;
  return best;
}

const char* LaneIsaName(LaneIsa isa) {
  switch (isa) {
    case LaneIsa::kBest: return LaneIsaName(BestLaneIsa());
    case LaneIsa::kGeneric: return "generic (2 lanes)";
    case LaneIsa::kAvx2: return "AVX2 (4 lanes)";
    case LaneIsa::kAvx512: return "AVX-512 (8 lanes)";
  }
  return "?";
}

int LaneWidth(LaneIsa isa) {
  switch (isa) {
    case LaneIsa::kBest: return LaneWidth(BestLaneIsa());
    case LaneIsa::kGeneric: return 2;
    case LaneIsa::kAvx2: return 4;
    case LaneIsa::kAvx512: return 8;
  }
  return 1;
}

bool VectorStepable(std::span<const nn::Network* const> nets, const TaskParams& p) {
  if (nets.empty() || p.task != Task::kFollow) return false;
  const nn::NetworkShape& s = nets.front()->shape();
  if (s.hidden > kMaxVectorHidden) return false;
  for (const nn::Network* n : nets) {
    const nn::NetworkShape& t = n->shape();
    if (!Batchable(*n, p) || t.inputs != s.inputs || t.hidden != s.hidden || t.input_min != s.input_min ||
        t.input_max != s.input_max || t.output_min != s.output_min || t.output_max != s.output_max)
      return false;
  }
  return true;
}

void StepVectorLanes(std::span<const nn::Network* const> nets, const TaskParams& p, std::span<Rng> rngs,
                     std::span<double> scores) {
  const LaneIsa isa = p.lane_isa == LaneIsa::kBest ? BestLaneIsa() : p.lane_isa;
  SHOAL_DEMAND(nets.size() == rngs.size() && nets.size() == scores.size());
  SHOAL_DEMAND(VectorStepable(nets, p));
  SHOAL_THROW_UNLESS(LaneIsaSupported(isa), std::string("lane instruction set ") + LaneIsaName(isa) +
                                                 ": this CPU does not run it");
  p.sim.Validate();
  const LaneJob job{nets, &p, rngs, scores};
  switch (isa) {
#if SHOAL_LANES_X86_ISAS
    case LaneIsa::kAvx512: avx512_lanes::Run(job); return;
    case LaneIsa::kAvx2: avx2_lanes::Run(job); return;
#else
    case LaneIsa::kAvx512:
    case LaneIsa::kAvx2: break;
#endif
    case LaneIsa::kBest:
    case LaneIsa::kGeneric: generic_lanes::Run(job); return;
  }
  generic_lanes::Run(job);
}

}  // namespace shoal::train

#pragma GCC diagnostic pop
