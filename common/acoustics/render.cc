#include "common/acoustics/render.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace shoal::acoustics {

void RenderParams::Validate() const {
  ChirpParams c = chirp;
  c.sample_rate = sample_rate;
  c.Validate();
  ListenerParams l = listener;
  l.sample_rate = sample_rate;
  l.Validate();
  bands.Validate();
  if (!(speed_of_sound > 0)) throw std::invalid_argument("speed_of_sound = " + std::to_string(speed_of_sound) + ": expected > 0");
  if (!(harmonic_level >= 0 && harmonic_level <= 1))
    throw std::invalid_argument("harmonic_level = " + std::to_string(harmonic_level) + ": expected 0..1");
  if (!(noise >= 0)) throw std::invalid_argument("noise = " + std::to_string(noise) + ": expected >= 0");
  if (wall) {
    const double n = std::hypot(wall->normal.x, wall->normal.y);
    if (!(std::abs(n - 1) < 1e-6)) throw std::invalid_argument("wall normal: expected a unit vector");
    if (!(wall->reflection >= 0 && wall->reflection <= 1))
      throw std::invalid_argument("wall reflection = " + std::to_string(wall->reflection) + ": expected 0..1");
  }
}

AcousticEars::AcousticEars(const RenderParams& p, const sim::SimParams& sim, const std::vector<int>& leader_of)
    : p_(p), sim_(sim), leader_of_(leader_of), noise_(Rng::Derive(p.seed, 0x6e6f6973ULL)) {
  p.Validate();
  const int n = static_cast<int>(leader_of.size());
  plan_ = PlanBands(n, p.bands);
  for (const Band& b : plan_) {
    ChirpParams c = p.chirp;
    c.sample_rate = p.sample_rate;
    c.f_start = b.lo;
    c.f_end = b.hi;
    chirps_.emplace_back(c);
    if (p.harmonic_level > 0) {
      ChirpParams h = c;
      h.f_start = 2 * b.lo;
      h.f_end = 2 * b.hi;
      h.amplitude = c.amplitude * p.harmonic_level;
      if (h.f_end >= p.sample_rate / 2)
        throw std::invalid_argument("band " + std::to_string(b.lo) + "-" + std::to_string(b.hi) +
                                    " Hz: its 2nd harmonic is above the Nyquist frequency; raise the sample rate");
      harmonics_.emplace_back(h);
    }
  }
  ChirpParams c0 = p.chirp;
  c0.sample_rate = p.sample_rate;
  c0.f_start = plan_[0].lo;
  c0.f_end = plan_[0].hi;
  reference_ = ReferencePower(c0, sim.near_field, p.spreading);
  ListenerParams lp = p.listener;
  lp.sample_rate = p.sample_rate;
  listeners_.resize(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i)
    if (leader_of[static_cast<size_t>(i)] >= 0) listeners_[static_cast<size_t>(i)] = std::make_unique<Listener>(lp, plan_);
  latest_.assign(static_cast<size_t>(n), std::vector<sim::SensorReading>(static_cast<size_t>(n)));
  ready_.assign(static_cast<size_t>(n), 0);
}

void AcousticEars::RenderEar(const sim::World& world, int listener, sim::Vec2 ear, std::span<float> out) {
  for (float& x : out) x = p_.noise > 0 ? static_cast<float>(p_.noise * noise_.Normal()) : 0.0f;
  const double r0 = sim_.near_field;
  auto add = [&](size_t s, sim::Vec2 at, double extra_gain, double volume) {
    const double d = sim::Distance(ear, at);
    // Pressure goes as the square root of the power the analytic model calls volume.
    const auto g = static_cast<float>(extra_gain * std::sqrt(volume) * AmplitudeGain(p_.spreading, d, r0));
    const auto delay = static_cast<int64_t>(std::llround(d / p_.speed_of_sound * p_.sample_rate));
    chirps_[s].Mix(sample_ - delay, out, g);
    if (!harmonics_.empty()) harmonics_[s].Mix(sample_ - delay, out, g);
  };
  for (int s = 0; s < world.size(); ++s) {
    if (s == listener) continue;  // its own chirp is filtered out by band; leaving it out saves the work
    const auto si = static_cast<size_t>(s);
    const sim::Vec2 src = world.robot(s).pos;
    const double vol = world.Volume(s);
    add(si, src, 1.0, vol);
    if (p_.wall) {
      // An echo reaches an ear on the robots' side from a source on it; the
      // wall itself is not an obstacle in the simulated world.
      const double side = sim::Dot(src - p_.wall->point, p_.wall->normal);
      if (side > 0 && sim::Dot(ear - p_.wall->point, p_.wall->normal) > 0)
        add(si, src - (2 * side) * p_.wall->normal, p_.wall->reflection, vol);
    }
  }
}

void AcousticEars::RenderUntil(const sim::World& world, int64_t end) {
  while (sample_ < end) {
    // In blocks of at most a tenth of a second, so the buffers stay small.
    const auto n = static_cast<size_t>(std::min<int64_t>(end - sample_, static_cast<int64_t>(p_.sample_rate / 10)));
    left_.resize(n);
    right_.resize(n);
    for (int i = 0; i < world.size(); ++i) {
      auto& l = listeners_[static_cast<size_t>(i)];
      if (!l) continue;
      RenderEar(world, i, world.LeftEar(i), left_);
      RenderEar(world, i, world.RightEar(i), right_);
      l->Push(left_, right_, [&](const ListenerUpdate& u) {
        if (!u.valid) {
          held_ += ready_[static_cast<size_t>(i)];
          return;
        }
        ready_[static_cast<size_t>(i)] = 1;
        for (size_t s = 0; s < u.bands.size(); ++s)
          latest_[static_cast<size_t>(i)][s] = {sim_.left_gain * u.bands[s].left / reference_,
                                                sim_.right_gain * u.bands[s].right / reference_};
      });
    }
    sample_ += static_cast<int64_t>(n);
  }
}

void AcousticEars::Listen(const sim::World& world) {
  if (ticks_ == 0) {
    // The robots stood where they start for as long as the listener needs
    // to fill its average, so that the first tick already has a reading:
    // no zeros passed on as if heard.
    const Listener* any = nullptr;
    for (const auto& l : listeners_)
      if (l) any = l.get();
    if (any) {
      const int64_t average = std::max<int64_t>(1, std::llround(p_.listener.average_s * p_.listener.update_hz));
      sample_ = -(any->frame() + (average - 1) * any->hop());
      RenderUntil(world, 0);
    }
  }
  RenderUntil(world, static_cast<int64_t>(std::floor(static_cast<double>(ticks_ + 1) * sim_.dt * p_.sample_rate)));
  ++ticks_;
}

sim::SensorReading AcousticEars::Hear(const sim::World&, int listener, int source, Rng*) {
  if (!ready_[static_cast<size_t>(listener)]) {
    ++not_ready_;
    return {};
  }
  return latest_[static_cast<size_t>(listener)][static_cast<size_t>(source)];
}

double ReferencePower(const ChirpParams& c, double near_field, Spreading spreading) {
  // The mean power of one period at amplitude gain 1, per Hz of band, times
  // the power gain at 1 m (near_field^2 for spherical spreading).
  const std::vector<float> period = ChirpPeriod(c);
  double e = 0;
  for (float x : period) e += static_cast<double>(x) * x;
  const double g = AmplitudeGain(spreading, 1.0, near_field);
  return e / static_cast<double>(period.size()) / (c.f_end - c.f_start) * g * g;
}

sim::SensorModelFactory AcousticEarsFactory(const RenderParams& p, const sim::SimParams& sim) {
  p.Validate();
  return [p, sim](const std::vector<int>& leader_of) { return std::make_unique<AcousticEars>(p, sim, leader_of); };
}

}  // namespace shoal::acoustics
