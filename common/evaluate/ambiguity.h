// The front/back ambiguity test of §5.6: a robot that can turn but not move,
// and a source driven straight at the middle of its front, between its ears,
// and on past it. Ears equidistant from the source hear the same, so a purely
// reactive controller sees nothing to turn for, before or after the pass; a
// controller that looks at the past can notice the sound falling once the
// source has gone by, and turn round. Run fast and slow: the dissertation found its
// principle-parts network reacts only if the source moves fast enough for a
// gradient to show in its input history.
#pragma once

#include <cstdint>
#include <vector>

#include "common/control/controller.h"
#include "common/sim/world.h"

namespace shoal::evaluate {

struct AmbiguityParams {
  sim::SimParams sim;
  std::vector<double> speeds = {0.2, 1.5};  // m/s of the source
  double start_distance = 8;  // m in front of the robot
  double run_past = 8;        // m the source drives on behind it
  double follow_deg = 45;     // facing within this of the source at the end: it followed
  // Facing within symmetric_deg over the source's last symmetric_m before the
  // ears: the pass was symmetric. 1 deg: a winner-take-all net's smallest
  // turn is 3.6 deg a tick, so one turn there breaks it.
  double symmetric_deg = 1;
  double symmetric_m = 1;
  // For its first warm_up the robot listens while the source drives in, its
  // turns discarded (the controller is not told: one that counts its own
  // turns, like the behavior search, is then out of step, harmless at 0.5 s
  // since that search needs 1 s of history). So an input window of up to
  // warm_up / dt readings (25) starts full, not with the made-up flat history
  // of an empty window, which reads "level stable" and may start a turn that
  // breaks the symmetry being tested.
  double warm_up = 0.5;       // s
  uint64_t seed = 1;
  void Validate() const;
};

struct AmbiguityRun {
  double speed = 0;
  double pass_time = 0;        // s: the source passed between the ears
  bool followed = false;       // faced the source at the end, and had since follow_delay
  double follow_delay = -1;    // s after the pass from which it kept facing the source; -1 never
  double final_bearing_deg = 0;  // |source bearing - heading| at the end, 0 = facing it
  double turned_before_pass_deg = 0;  // largest |heading| between the warm-up and the pass (a fooled robot: 0)
  // Largest |heading| over the source's last symmetric_m before the ears. Only
  // a robot that faced it all that way (within symmetric_deg) meets the
  // ambiguity: one turned, or wobbling, hears the pass lopsided, and any
  // controller can follow that.
  double approach_off_deg = 0;
  bool symmetric = false;  // approach_off_deg <= symmetric_deg
  bool resolved() const { return symmetric && followed; }
};

// `make` gives a fresh controller for each speed.
template <class Make>
std::vector<AmbiguityRun> RunAmbiguity(const AmbiguityParams& p, Make&& make);
AmbiguityRun RunAmbiguityOnce(const AmbiguityParams& p, double speed, control::Controller& c);
// Where the source passes between the ears: this far ahead of the centre.
double EarLine(const sim::SimParams& sim);
uint64_t WarmUpSteps(const AmbiguityParams& p);

template <class Make>
std::vector<AmbiguityRun> RunAmbiguity(const AmbiguityParams& p, Make&& make) {
  std::vector<AmbiguityRun> out;
  for (double s : p.speeds) {
    auto c = make();
    out.push_back(RunAmbiguityOnce(p, s, *c));
  }
  return out;
}

}  // namespace shoal::evaluate
