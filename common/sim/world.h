// The simulated world of the seed's chapter 3 (SPEC §3): a 2-D plane stepped
// every dt, robots that turn in place and move up to a top speed with no
// acceleration model, two omnidirectional ears per robot, inverse-square
// sound from each robot whose volume is an ambient level plus a part that
// grows with speed, and billiard collisions between round robots.
//
// Angles are radians, counter-clockwise from +x. A robot's front is its
// heading; its ears sit at +/- sensor_angle from the front (the seed's 135 and
// 45 degrees with the front at 90) at sensor_offset from the centre.
//
// Frequency-multiplexed identity is modelled by asking for one source at a
// time: Hear(listener, source) is what the listener's ears pick up in the
// source's band, and nothing else.
//
// Not thread-safe; deterministic (collisions are resolved in a fixed order).
#pragma once

#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "common/base/rng.h"

namespace shoal::sim {

struct Vec2 {
  double x = 0, y = 0;
};
inline Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
inline Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
inline Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
inline double Dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
inline double Norm(Vec2 a) { return std::sqrt(Dot(a, a)); }
inline double Distance(Vec2 a, Vec2 b) { return Norm(a - b); }

// Wraps an angle to (-pi, pi].
double WrapAngle(double a);

struct SimParams {
  double dt = 0.02;                // s
  double top_speed = 1.8;          // m/s
  double max_turn_rate = M_PI;     // rad/s
  double sensor_offset = 0.5;      // m, 0.25..5
  double sensor_angle = M_PI / 4;  // rad from the front
  double left_gain = 1.0;
  double right_gain = 1.0;
  double ambient_volume = 1.0;     // source level of a robot at rest
  double speed_volume_gain = 0.5;  // extra source level per m/s
  double near_field = 0.1;         // m; the inverse-square law is capped inside this
  double sensor_noise = 0.0;       // relative s.d. of multiplicative ear noise
  bool collisions = true;
  double collision_radius = 1.0;   // m; centres closer than this are in contact

  double max_turn_per_step() const { return max_turn_rate * dt; }
  // Throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

struct RobotState {
  Vec2 pos;
  double heading = 0;  // rad
  double speed = 0;    // m/s
};

// What a controller asks of the body for one step; clamped by the world.
struct Action {
  double turn = 0;   // heading change this step, rad
  double speed = 0;  // m/s
};

// Intensity in one source's band at the two ears.
struct SensorReading {
  double left = 0, right = 0;
};

class World {
 public:
  World(const SimParams& params, std::vector<RobotState> robots);

  const SimParams& params() const { return params_; }
  int size() const { return static_cast<int>(robots_.size()); }
  const RobotState& robot(int i) const { return robots_[i]; }
  std::span<const RobotState> robots() const { return robots_; }
  void set_robot(int i, const RobotState& s);
  double time() const { return static_cast<double>(tick_) * params_.dt; }
  uint64_t tick() const { return tick_; }

  // Source level of robot i (ambient + speed part).
  double Volume(int i) const { return params_.ambient_volume + params_.speed_volume_gain * robots_[i].speed; }
  // What `listener` hears of `source`. With sensor_noise > 0, `rng` must be given.
  SensorReading Hear(int listener, int source, Rng* rng = nullptr) const;
  Vec2 LeftEar(int i) const;
  Vec2 RightEar(int i) const;

  // Applies one action per robot (clamped), moves every robot, then resolves
  // collisions if enabled. actions.size() == size().
  void Step(std::span<const Action> actions);

  // Contacts resolved so far (pairs that met while approaching).
  uint64_t collisions() const { return collisions_; }
  // Pairs (i < j) in contact during the last Step, before resolution.
  const std::vector<std::pair<int, int>>& last_contacts() const { return contacts_; }

 private:
  void ResolveCollisions();
  void FindContacts();

  SimParams params_;
  std::vector<RobotState> robots_;
  std::vector<double> cos_h_, sin_h_;
  double cos_ear_, sin_ear_;
  uint64_t tick_ = 0;
  uint64_t collisions_ = 0;
  std::vector<std::pair<int, int>> contacts_;
  // Spatial hash grid, rebuilt every step (counting sort into buckets).
  std::vector<int64_t> cell_x_, cell_y_;
  std::vector<uint32_t> bucket_of_, bucket_start_, order_, fill_;
};

}  // namespace shoal::sim
