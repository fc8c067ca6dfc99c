// The listening program (§4.1): two microphone channels in, the
// power in each leader's band out, for one band or many at once. Every
// update (4 per second by default) takes the last half second of each
// channel under a sine window — successive windows overlap by half, and
// their squares sum to one, so every sample counts once whatever the chirp's
// phase against the frames — zero-pads it to a power of two, and computes
// its power spectrum with FFTW (real to complex). A band's power is the sum
// of its bins' powers, scaled so that it is the mean power per sample the
// band carried over the frame, divided by the band width; the reading is
// the running average of the last second of updates.
//
// Plans and buffers are made once at construction; Push allocates nothing.
// Non-finite samples are counted, and an update whose frame held any is
// marked invalid instead of passing on a made-up value; denormals are
// flushed to zero (and counted) so that they cannot slow the FFT down.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "common/acoustics/band_plan.h"

namespace shoal::acoustics {

struct ListenerParams {
  double sample_rate = 11025;  // Hz
  double update_hz = 4;        // new readings per second
  double average_s = 1.0;      // running average over this much time
  void Validate() const;
};

struct BandReading {
  double left = 0, right = 0;  // running-average power per Hz of band
};

struct ListenerUpdate {
  uint64_t index = 0;       // 0, 1, 2, ... since the start
  int64_t end_sample = 0;   // the frame ends just before this sample
  // false until the oldest averaged frame is all audio (a frame plus
  // average - 1 hops: 1.25 s by default), and while a non-finite sample is
  // inside the averaged frames: such a reading is not passed on.
  bool valid = true;
  std::span<const BandReading> bands;  // one per band, in the listener's order
};

class Listener {
 public:
  // Throws std::invalid_argument for a band outside (0, Nyquist), one that
  // holds no FFT bin, or no bands.
  Listener(const ListenerParams& p, std::vector<Band> bands);
  ~Listener();
  Listener(const Listener&) = delete;
  Listener& operator=(const Listener&) = delete;

  // Feeds the next samples of both channels (same length). Calls
  // on_update(const ListenerUpdate&) for every update they complete.
  template <class F>
  void Push(std::span<const float> left, std::span<const float> right, F&& on_update) {
    size_t at = 0;
    while (at < left.size()) {
      const size_t n = Take(left.subspan(at), right.subspan(at));
      at += n;
      if (due_ == 0) on_update(Update());
    }
  }

  const std::vector<Band>& bands() const { return bands_; }
  int hop() const { return hop_; }
  int frame() const { return frame_; }
  int fft_size() const { return fft_size_; }
  uint64_t non_finite_samples() const { return non_finite_; }
  uint64_t denormal_samples() const { return denormal_; }
  // The band power of a single frame (before averaging), per channel.
  std::span<const BandReading> frame_power() const { return frame_power_; }

 private:
  size_t Take(std::span<const float> left, std::span<const float> right);  // up to the next update
  ListenerUpdate Update();

  struct Fft;
  ListenerParams p_;
  std::vector<Band> bands_;
  int hop_ = 0, frame_ = 0, fft_size_ = 0, average_ = 0;
  std::vector<std::array<int, 2>> bins_;  // [first, last] bin per band
  std::array<std::vector<float>, 2> ring_;  // the last frame of each channel
  std::vector<float> window_;
  std::unique_ptr<Fft> fft_;
  int64_t samples_ = 0;
  int due_ = 0;            // samples until the next update
  std::vector<int64_t> bad_at_;  // sample index of the latest non-finite sample per channel
  std::vector<BandReading> frame_power_, history_, average_out_;  // history_: average_ x bands
  std::vector<uint8_t> history_valid_;
  uint64_t updates_ = 0, non_finite_ = 0, denormal_ = 0;
};

}  // namespace shoal::acoustics
