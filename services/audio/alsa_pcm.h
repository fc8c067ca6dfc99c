// One ALSA PCM, opened, configured and closed by RAII: 16-bit interleaved
// frames at the rate asked for or the nearest the device offers, and the
// fewest channels it takes of at least those asked for, which the caller
// reads back and adapts to. A capture is started at once. A missing or busy device, too few
// channels, or a format it cannot do, is a one-line error naming the device.
// Xruns are recovered (snd_pcm_recover) and counted, never hidden.
#pragma once

#include <cstdint>
#include <span>
#include <string>

typedef struct _snd_pcm snd_pcm_t;

namespace shoal::audio {

class AlsaPcm {
 public:
  enum class Direction { kCapture, kPlayback };
  // Throws std::runtime_error "capture device 'NAME': REASON".
  AlsaPcm(const std::string& device, Direction dir, unsigned rate, unsigned channels, unsigned period_frames);
  ~AlsaPcm();
  AlsaPcm(const AlsaPcm&) = delete;
  AlsaPcm& operator=(const AlsaPcm&) = delete;

  // Reads up to out.size() / channels frames (one period at most, as the
  // file plugin needs), waiting at most 100 ms; returns frames read, 0 when
  // none came, on a signal, or after a recovered xrun.
  size_t Read(std::span<int16_t> out);
  // Writes all of `in` (frames x channels); recovers xruns on the way.
  void Write(std::span<const int16_t> in);

  unsigned rate() const { return rate_; }
  unsigned channels() const { return channels_; }
  unsigned period() const { return period_; }
  uint64_t xruns() const { return xruns_; }
  const std::string& device() const { return device_; }

 private:
  [[noreturn]] void Fail(const std::string& what, int err) const;
  std::string device_, kind_;
  Direction dir_;
  snd_pcm_t* pcm_ = nullptr;
  unsigned rate_ = 0, channels_ = 0, period_ = 0;
  uint64_t xruns_ = 0;
};

}  // namespace shoal::audio
