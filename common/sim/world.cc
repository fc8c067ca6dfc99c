#include "common/sim/world.h"

#include <algorithm>
#include <string>

#include "common/base/check.h"

namespace shoal::sim {

double WrapFarAngle(double a) {
  a = std::remainder(a, 2.0 * M_PI);
  if (a <= -M_PI) a += 2.0 * M_PI;
  return a;
}

void SimParams::Validate() const {
  auto positive = [](double v, const char* name) {
    SHOAL_THROW_UNLESS(std::isfinite(v) && v > 0, std::string(name) + " = " + std::to_string(v) + ": expected > 0");
  };
  positive(dt, "dt_s");
  positive(top_speed, "top_speed_mps");
  positive(max_turn_rate, "max_turn_rate_dps");
  SHOAL_THROW_UNLESS(sensor_offset >= 0.25 && sensor_offset <= 5.0,
                     "sensor_offset_m = " + std::to_string(sensor_offset) + ": expected 0.25..5");
  SHOAL_THROW_UNLESS(sensor_angle > 0 && sensor_angle < M_PI / 2,
                     "sensor_angle_deg: expected 0 < angle < 90");
  SHOAL_THROW_UNLESS(left_gain >= 0 && right_gain >= 0, "left_gain/right_gain: expected >= 0");
  SHOAL_THROW_UNLESS(ambient_volume > 0, "ambient_volume: expected > 0 (a robot at rest must be audible)");
  SHOAL_THROW_UNLESS(speed_volume_gain >= 0, "speed_volume_gain: expected >= 0");
  positive(near_field, "near_field_m");
  SHOAL_THROW_UNLESS(sensor_noise >= 0 && sensor_noise < 1, "sensor_noise = " + std::to_string(sensor_noise) + ": expected 0 <= noise < 1");
  positive(collision_radius, "collision_radius_m");
}

World::World(const SimParams& params, std::vector<RobotState> robots)
    : params_(params), robots_(std::move(robots)) {
  params_.Validate();
  cos_ear_ = std::cos(params_.sensor_angle);
  sin_ear_ = std::sin(params_.sensor_angle);
  cos_h_.resize(robots_.size());
  sin_h_.resize(robots_.size());
  left_gain_.assign(robots_.size(), params_.left_gain);
  right_gain_.assign(robots_.size(), params_.right_gain);
  for (int i = 0; i < size(); ++i) set_robot(i, robots_[i]);
}

void World::set_robot(int i, const RobotState& s) {
  robots_[i] = s;
  body::Place(robots_[i], cos_h_[i], sin_h_[i]);
}

void World::set_sensor_noise(double noise) {
  SHOAL_THROW_UNLESS(noise >= 0 && noise < 1, "sensor_noise = " + std::to_string(noise) + ": expected 0 <= noise < 1");
  params_.sensor_noise = noise;
}

void World::set_ear_gains(int i, double left, double right) {
  SHOAL_THROW_UNLESS(std::isfinite(left) && left >= 0 && std::isfinite(right) && right >= 0,
                     "ear gains " + std::to_string(left) + "/" + std::to_string(right) + ": expected >= 0");
  left_gain_[i] = left;
  right_gain_[i] = right;
}

Vec2 World::LeftEar(int i) const {
  return body::LeftEar(robots_[i], cos_h_[i], sin_h_[i], params_.sensor_offset, cos_ear_, sin_ear_);
}

Vec2 World::RightEar(int i) const {
  return body::RightEar(robots_[i], cos_h_[i], sin_h_[i], params_.sensor_offset, cos_ear_, sin_ear_);
}

SensorReading World::Hear(int listener, int source, Rng* rng) const {
  const Vec2 src = robots_[source].pos;
  const double vol = Volume(source);
  SensorReading r{body::Intensity(LeftEar(listener), src, vol, left_gain_[listener], params_),
                  body::Intensity(RightEar(listener), src, vol, right_gain_[listener], params_)};
  if (params_.sensor_noise > 0) {
    SHOAL_DEMAND(rng != nullptr);
    body::AddNoise(r, params_, *rng);
  }
  return r;
}

void World::Step(std::span<const Action> actions) {
  SHOAL_DEMAND(actions.size() == robots_.size());
  for (size_t i = 0; i < robots_.size(); ++i) body::Move(robots_[i], cos_h_[i], sin_h_[i], actions[i], params_);
  ++tick_;
  contacts_.clear();
  if (params_.collisions && robots_.size() > 1) ResolveCollisions();
}

// Contacts come out in one fixed order, the order they are resolved in:
// by the lower index i, then by where the other robot's cell lies from i's
// (dx, then dy, each -1, 0, 1), then by the higher index j. Robots closer than
// the collision radius sit in the same or neighbouring cells of that size.
//
// The robots are kept sorted by cell (column, then row, then index), so that
// every cell a robot must be checked against lies just after it in the order
// (its own cell and the one above) or in one run of the next column (the
// three cells to the right), which a second cursor sweeps along: each pair
// is met once, reading memory in order. Robots move less than a cell a step,
// so last step's order is nearly sorted and an insertion sort mends it in
// about one pass. The pairs are then put in the resolution order.
void World::FindContacts() {
  const size_t n = robots_.size();
  SHOAL_DEMAND(n < (size_t{1} << 28));  // an index fits its 28 bits of a key
  const double cell = params_.collision_radius;
  const double r2 = cell * cell;
  if (order_.size() != n) {
    order_.resize(n);
    for (size_t i = 0; i < n; ++i) order_[i] = static_cast<uint32_t>(i);
  }
  // floor as an integer without a libm call (std::floor is one at this
  // build's instruction set); the same cell for any finite coordinate.
  auto cell_of = [cell](double v) {
    const double q = v / cell;
    const auto t = static_cast<int64_t>(q);
    return t - (q < static_cast<double>(t) ? 1 : 0);
  };
  sorted_.resize(n);
  for (size_t k = 0; k < n; ++k) {
    const Vec2 pos = robots_[order_[k]].pos;
    sorted_[k] = {pos.x, pos.y, cell_of(pos.x), cell_of(pos.y), order_[k]};
  }
  auto before = [](const Sorted& a, const Sorted& b) {
    if (a.cx != b.cx) return a.cx < b.cx;
    if (a.cy != b.cy) return a.cy < b.cy;
    return a.id < b.id;
  };
  // A shuffled start (a new world, robots placed anew) would make the
  // insertion sort quadratic: past a few moves a robot, sort outright.
  size_t moves = 0;
  const size_t move_limit = 8 * n + 64;
  for (size_t k = 1; k < n && moves <= move_limit; ++k) {
    const Sorted v = sorted_[k];
    size_t q = k;
    for (; q > 0 && before(v, sorted_[q - 1]); --q, ++moves) sorted_[q] = sorted_[q - 1];
    sorted_[q] = v;
  }
  if (moves > move_limit) std::sort(sorted_.begin(), sorted_.end(), before);
  for (size_t k = 0; k < n; ++k) order_[k] = sorted_[k].id;

  // Key: i, then the neighbour's place 0..8 ((dx + 1) * 3 + dy + 1), then j.
  keys_.clear();
  auto check = [&](const Sorted& a, const Sorted& b) {
    const double dx = b.x - a.x, dy = b.y - a.y;
    if (!(dx * dx + dy * dy < r2)) return;  // as the brute force: a NaN distance is no contact
    const Sorted& lo = a.id < b.id ? a : b;
    const Sorted& hi = a.id < b.id ? b : a;
    const auto place = static_cast<uint64_t>((hi.cx - lo.cx + 1) * 3 + (hi.cy - lo.cy + 1));
    keys_.push_back(static_cast<uint64_t>(lo.id) << 36 | place << 32 | hi.id);
  };
  size_t right = 0;  // the first robot at or after cell (cx + 1, cy - 1)
  for (size_t k = 0; k < n; ++k) {
    const Sorted& a = sorted_[k];
    for (size_t q = k + 1; q < n && sorted_[q].cx == a.cx && sorted_[q].cy <= a.cy + 1; ++q) check(a, sorted_[q]);
    const int64_t nx = a.cx + 1, ny = a.cy - 1;
    while (right < n && (sorted_[right].cx < nx || (sorted_[right].cx == nx && sorted_[right].cy < ny))) ++right;
    for (size_t q = right; q < n && sorted_[q].cx == nx && sorted_[q].cy <= a.cy + 1; ++q) check(a, sorted_[q]);
  }
  std::sort(keys_.begin(), keys_.end());
  for (uint64_t key : keys_)
    contacts_.emplace_back(static_cast<int>(key >> 36), static_cast<int>(key & 0xffffffffULL));
}

void World::ResolveCollisions() {
  FindContacts();
  const double radius = params_.collision_radius;
  for (auto [i, j] : contacts_) {
    RobotState& a = robots_[i];
    RobotState& b = robots_[j];
    Vec2 d = b.pos - a.pos;
    double dist = Norm(d);
    Vec2 n = dist > 1e-12 ? (1.0 / dist) * d : Vec2{1.0, 0.0};
    Vec2 va{a.speed * cos_h_[i], a.speed * sin_h_[i]};
    Vec2 vb{b.speed * cos_h_[j], b.speed * sin_h_[j]};
    // Equal point masses, no deformation (billiards): swap the normal
    // components of the velocities if the pair is closing.
    const double closing = Dot(va - vb, n);
    if (closing > 0) {
      va = va - closing * n;
      vb = vb + closing * n;
      ++collisions_;
      auto set_velocity = [&](int k, Vec2 v) {
        RobotState& r = robots_[k];
        const double s = Norm(v);
        r.speed = std::min(s, params_.top_speed);
        if (s > 1e-12) {
          r.heading = std::atan2(v.y, v.x);
          cos_h_[k] = v.x / s;
          sin_h_[k] = v.y / s;
        }
      };
      set_velocity(i, va);
      set_velocity(j, vb);
    }
    // Push the pair apart along the normal so that they just touch.
    const double overlap = radius - dist;
    if (overlap > 0) {
      a.pos = a.pos - (0.5 * overlap) * n;
      b.pos = b.pos + (0.5 * overlap) * n;
    }
  }
}

}  // namespace shoal::sim
