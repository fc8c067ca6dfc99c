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

void World::FindContacts() {
  const size_t n = robots_.size();
  const double cell = params_.collision_radius;
  const double r2 = cell * cell;
  size_t buckets = 1;
  while (buckets < 2 * n) buckets <<= 1;
  const uint64_t mask = buckets - 1;
  auto hash = [mask](int64_t cx, int64_t cy) {
    uint64_t h = static_cast<uint64_t>(cx) * 0x9e3779b97f4a7c15ULL ^ static_cast<uint64_t>(cy) * 0xc2b2ae3d27d4eb4fULL;
    return static_cast<uint32_t>((h ^ (h >> 29)) & mask);
  };
  cell_x_.resize(n);
  cell_y_.resize(n);
  bucket_of_.resize(n);
  order_.resize(n);
  bucket_start_.assign(buckets + 1, 0);
  for (size_t i = 0; i < n; ++i) {
    cell_x_[i] = static_cast<int64_t>(std::floor(robots_[i].pos.x / cell));
    cell_y_[i] = static_cast<int64_t>(std::floor(robots_[i].pos.y / cell));
    bucket_of_[i] = hash(cell_x_[i], cell_y_[i]);
    ++bucket_start_[bucket_of_[i] + 1];
  }
  for (size_t b = 0; b < buckets; ++b) bucket_start_[b + 1] += bucket_start_[b];
  {
    // Stable counting sort: robots in a bucket stay in index order.
    fill_.assign(bucket_start_.begin(), bucket_start_.end() - 1);
    for (size_t i = 0; i < n; ++i) order_[fill_[bucket_of_[i]]++] = static_cast<uint32_t>(i);
  }
  for (size_t i = 0; i < n; ++i) {
    const int64_t cx = cell_x_[i], cy = cell_y_[i];
    for (int64_t dx = -1; dx <= 1; ++dx) {
      for (int64_t dy = -1; dy <= 1; ++dy) {
        const uint32_t b = hash(cx + dx, cy + dy);
        for (uint32_t k = bucket_start_[b]; k < bucket_start_[b + 1]; ++k) {
          const uint32_t j = order_[k];
          if (j <= i || cell_x_[j] != cx + dx || cell_y_[j] != cy + dy) continue;
          const Vec2 d = robots_[j].pos - robots_[i].pos;
          if (Dot(d, d) < r2) contacts_.emplace_back(static_cast<int>(i), static_cast<int>(j));
        }
      }
    }
  }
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
