// The acoustic rendering mode of the world (after §4.1): instead of the
// analytic intensity, each follower's two microphones get the sound itself —
// every robot's chirp in its own band of the plan, delayed by distance over
// the speed of sound and attenuated by the spreading model per microphone,
// each source as loud as the world says it is (ambient plus speed), plus
// ambient noise, the loudspeakers' 2nd harmonic at a set level, and
// optionally one reflecting wall (an image source behind it, the wall
// problem of fig 4.5) — and the follower's reading is what the listener
// measures in its leader's band, calibrated to the analytic model's units so
// that the same controllers run on either.
//
// By default the listener updates 4 times a second over the last second (the
// dissertation's listening program, matched to chirps 400 ms a second), so a
// follower's readings lag by most of a second; shorter, more frequent chirps
// with a matching average lag less. Before the first tick the robots are
// heard standing at their start for as long as the listener needs to fill
// its average (1.25 s by default), so every tick has a reading.
//
// Readings are in the analytic model's units for spherical spreading (equal
// at every distance); cylindrical spreading reads equal at 1 m and falls as
// 1 / d beyond, not 1 / d^2 — that is the point of choosing it.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "common/acoustics/band_plan.h"
#include "common/acoustics/chirp.h"
#include "common/acoustics/listener.h"
#include "common/acoustics/spreading.h"
#include "common/base/rng.h"
#include "common/sim/sensor_model.h"

namespace shoal::acoustics {

struct Wall {
  sim::Vec2 point{0, 0};   // any point on it
  sim::Vec2 normal{0, 1};  // unit, toward the side the robots are on
  double reflection = 0.7; // of the pressure amplitude
};

struct RenderParams {
  double sample_rate = 11025;
  ChirpParams chirp;             // duration, period, ramp, amplitude (the band comes from the plan)
  ListenerParams listener;       // update rate and averaging (the sample rate is the one above)
  BandPlanParams bands;          // one band per robot, Table 4.3 by default
  Spreading spreading = Spreading::kSpherical;
  double speed_of_sound = 343;   // m/s (air; water: 1500)
  double harmonic_level = 0.0;   // 2nd-harmonic amplitude over the fundamental's
  double noise = 0.0;            // s.d. of white noise at each microphone, full scale 1
  std::optional<Wall> wall;
  uint64_t seed = 1;             // the noise
  void Validate() const;
};

class AcousticEars : public sim::SensorModel {
 public:
  // Throws std::invalid_argument when the plan has no band for every robot.
  AcousticEars(const RenderParams& p, const sim::SimParams& sim, const std::vector<int>& leader_of);
  void Listen(const sim::World& world) override;
  sim::SensorReading Hear(const sim::World& world, int listener, int source, Rng* rng) override;

  const std::vector<Band>& plan() const { return plan_; }
  uint64_t not_ready() const { return not_ready_; }  // Hear calls answered with zeros (before the first Listen)
  uint64_t held() const { return held_; }            // readings held over an invalid update
  // The calibration: band power per Hz of a source of volume 1 at 1 m.
  double reference_power() const { return reference_; }

 private:
  void RenderEar(const sim::World& world, int listener, sim::Vec2 ear, std::span<float> out);
  void RenderUntil(const sim::World& world, int64_t end_sample);

  RenderParams p_;
  sim::SimParams sim_;
  std::vector<int> leader_of_;
  std::vector<Band> plan_;
  std::vector<ChirpSource> chirps_, harmonics_;
  std::vector<std::unique_ptr<Listener>> listeners_;  // null for robots that follow nobody
  std::vector<std::vector<sim::SensorReading>> latest_;  // [listener][source]
  std::vector<uint8_t> ready_;
  std::vector<float> left_, right_;
  Rng noise_;
  int64_t sample_ = 0;
  uint64_t ticks_ = 0, not_ready_ = 0, held_ = 0;
  double reference_ = 1;
};

// The calibration from band power to the analytic model's units: the band
// power per Hz that a chirp `c` of volume 1 has at 1 m when its amplitude
// gain is 1 at `near_field` (spherical spreading). The audio service uses
// the same constant, so that real microphones read in the world's units.
double ReferencePower(const ChirpParams& c, double near_field, Spreading spreading = Spreading::kSpherical);

// A factory for formations (FormationParams::ears).
sim::SensorModelFactory AcousticEarsFactory(const RenderParams& p, const sim::SimParams& sim);

}  // namespace shoal::acoustics
