// The simulated world of the dissertation's chapter 3: a 2-D plane stepped
// every dt, robots that turn in place and move up to a top speed with no
// acceleration model, two omnidirectional ears per robot, inverse-square
// sound from each robot whose volume is an ambient level plus a part that
// grows with speed, and billiard collisions between round robots.
//
// Angles are radians, counter-clockwise from +x. A robot's front is its
// heading; its ears sit at +/- sensor_angle from the front (the
// dissertation's 135 and 45 degrees with the front at 90) at sensor_offset
// from the centre.
//
// Frequency-multiplexed identity is modelled by asking for one source at a
// time: Hear(listener, source) is what the listener's ears pick up in the
// source's band, and nothing else.
//
// Not thread-safe; deterministic (collisions are resolved in a fixed order).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "common/base/arith.h"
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

// WrapAngle's rare case (more than a turn away), out of line so that the
// usual case stays a few inline compares.
double WrapFarAngle(double a);

// Wraps an angle to (-pi, pi]. Inline: every robot wraps its heading every
// step, and a heading moves by at most a few degrees a step, so one add is
// the usual case.
inline double WrapAngle(double a) {
  if (a > M_PI && a <= 3 * M_PI) return a - 2.0 * M_PI;
  if (a <= -M_PI && a > -3 * M_PI) return a + 2.0 * M_PI;
  if (a > -M_PI && a <= M_PI) return a;
  return WrapFarAngle(a);
}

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
  bool operator==(const SimParams&) const = default;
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

// One robot's arithmetic, shared by World and by batched evaluations that
// step many independent two-robot worlds side by side (common/train): with
// the same sincos as World's, they match it bit for bit.
namespace body {

// Sets the heading (wrapped) and its cosine and sine, as a robot is placed.
inline void Place(RobotState& r, double& cos_h, double& sin_h) {
  r.heading = WrapAngle(r.heading);
  cos_h = std::cos(r.heading);
  sin_h = std::sin(r.heading);
}

inline void LibmSinCos(double x, double& sin_x, double& cos_x) { ::sincos(x, &sin_x, &cos_x); }

// Applies one clamped action and moves the robot for one step. A World turns
// with libm's sincos; a caller stepping many robots side by side may pass an
// inline one (shoal::SinCos) that its loop can overlap.
template <void (*SinCosFn)(double, double&, double&) = LibmSinCos>
inline void Move(RobotState& r, double& cos_h, double& sin_h, const Action& a, const SimParams& p) {
  const double max_turn = p.max_turn_per_step();
  const double turn = Clamp(a.turn, -max_turn, max_turn);
  r.speed = Clamp(a.speed, 0.0, p.top_speed);
  if (turn != 0.0) {
    r.heading = WrapAngle(r.heading + turn);
    SinCosFn(r.heading, sin_h, cos_h);
  }
  r.pos.x += r.speed * p.dt * cos_h;
  r.pos.y += r.speed * p.dt * sin_h;
}

// Where a robot's ears are; cos_ear/sin_ear of the sensor angle.
inline Vec2 LeftEar(const RobotState& r, double c, double s, double offset, double cos_ear, double sin_ear) {
  return {r.pos.x + offset * (c * cos_ear - s * sin_ear), r.pos.y + offset * (s * cos_ear + c * sin_ear)};
}
inline Vec2 RightEar(const RobotState& r, double c, double s, double offset, double cos_ear, double sin_ear) {
  return {r.pos.x + offset * (c * cos_ear + s * sin_ear), r.pos.y + offset * (s * cos_ear - c * sin_ear)};
}

// Source level of a robot (ambient + speed part).
inline double Volume(const RobotState& r, const SimParams& p) { return p.ambient_volume + p.speed_volume_gain * r.speed; }

// Noise-free intensity at an ear `ear` of a source at `src` of level `vol`.
inline double Intensity(Vec2 ear, Vec2 src, double vol, double gain, const SimParams& p) {
  const Vec2 d = ear - src;
  return gain * vol / std::max(Dot(d, d), p.near_field * p.near_field);
}

// Multiplicative ear noise, left then right (the order every caller draws in).
inline void AddNoise(SensorReading& r, const SimParams& p, Rng& rng) {
  r.left = std::max(0.0, r.left * (1.0 + p.sensor_noise * rng.Normal()));
  r.right = std::max(0.0, r.right * (1.0 + p.sensor_noise * rng.Normal()));
}

}  // namespace body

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
  double Volume(int i) const { return body::Volume(robots_[i], params_); }
  // What `listener` hears of `source`. With sensor_noise > 0, `rng` must be given.
  SensorReading Hear(int listener, int source, Rng* rng = nullptr) const;
  Vec2 LeftEar(int i) const;
  Vec2 RightEar(int i) const;

  // Applies one action per robot (clamped), moves every robot, then resolves
  // collisions if enabled. actions.size() == size().
  void Step(std::span<const Action> actions);

  // Robot i's ear gains from now on (a fouled or replaced microphone);
  // params().left_gain / right_gain until set. Throws std::invalid_argument
  // for a negative or non-finite gain.
  void set_ear_gains(int i, double left, double right);
  // Every ear's multiplicative noise from now on (a noisier world); 0 <= noise < 1.
  void set_sensor_noise(double noise);
  double left_gain(int i) const { return left_gain_[i]; }
  double right_gain(int i) const { return right_gain_[i]; }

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
  std::vector<double> left_gain_, right_gain_;
  double cos_ear_, sin_ear_;
  uint64_t tick_ = 0;
  uint64_t collisions_ = 0;
  std::vector<std::pair<int, int>> contacts_;
  // Robots sorted by cell, with what the contact search reads of them; the
  // order is kept from step to step (FindContacts).
  struct Sorted {
    double x, y;
    int64_t cx, cy;
    uint32_t id;
  };
  std::vector<Sorted> sorted_;
  std::vector<uint32_t> order_;
  std::vector<uint64_t> keys_;  // contacts found, as sortable keys (FindContacts)
};

}  // namespace shoal::sim
