#include "services/audio/alsa_pcm.h"

#include <alsa/asoundlib.h>

#include <stdexcept>

namespace shoal::audio {

void AlsaPcm::Fail(const std::string& what, int err) const {
  throw std::runtime_error(kind_ + " device '" + device_ + "': " + what + ": " + snd_strerror(err));
}

AlsaPcm::AlsaPcm(const std::string& device, Direction dir, unsigned rate, unsigned channels, unsigned period_frames)
    : device_(device), kind_(dir == Direction::kCapture ? "capture" : "playback"), dir_(dir) {
  // Capture does not block: Read waits at most 100 ms, so that a device that
  // delivers nothing is noticed (the caller's stall timeout) and a stop request is heard.
  int err = snd_pcm_open(&pcm_, device.c_str(), dir == Direction::kCapture ? SND_PCM_STREAM_CAPTURE : SND_PCM_STREAM_PLAYBACK,
                         dir == Direction::kCapture ? SND_PCM_NONBLOCK : 0);
  if (err < 0) {
    pcm_ = nullptr;
    Fail(err == -EBUSY ? "busy (another program has it open)" : "cannot open", err);
  }
  snd_pcm_hw_params_t* hw = nullptr;
  snd_pcm_hw_params_alloca(&hw);
  auto check = [&](int e, const std::string& what) {
    if (e < 0) {
      snd_pcm_close(pcm_);
      pcm_ = nullptr;
      Fail(what, e);
    }
  };
  check(snd_pcm_hw_params_any(pcm_, hw), "no configuration");
  check(snd_pcm_hw_params_set_access(pcm_, hw, SND_PCM_ACCESS_RW_INTERLEAVED), "interleaved access refused");
  check(snd_pcm_hw_params_set_format(pcm_, hw, SND_PCM_FORMAT_S16_LE), "16-bit little-endian samples refused");
  // A card with more inputs than needed (a 4-input interface, a microphone
  // array) is opened with the fewest it takes of at least `channels`, and
  // the caller picks its own; one with fewer cannot serve.
  unsigned cmax = 0;
  check(snd_pcm_hw_params_get_channels_max(hw, &cmax), "no channel count");
  if (cmax < channels) {
    snd_pcm_close(pcm_);
    pcm_ = nullptr;
    throw std::runtime_error(kind_ + " device '" + device_ + "': offers at most " + std::to_string(cmax) + " channel" +
                             (cmax == 1 ? "" : "s") + ", " + std::to_string(channels) + " needed" +
                             (dir == Direction::kCapture ? " (for the left and right ear)" : ""));
  }
  check(snd_pcm_hw_params_set_channels_min(pcm_, hw, &channels), "no channel count >= " + std::to_string(channels));
  unsigned open_channels = 0;
  check(snd_pcm_hw_params_set_channels_first(pcm_, hw, &open_channels), "no channel count >= " + std::to_string(channels));
  unsigned r = rate;
  check(snd_pcm_hw_params_set_rate_near(pcm_, hw, &r, nullptr), "no rate near " + std::to_string(rate) + " Hz");
  snd_pcm_uframes_t period = period_frames;
  check(snd_pcm_hw_params_set_period_size_near(pcm_, hw, &period, nullptr), "period size refused");
  snd_pcm_uframes_t buffer = period * 4;
  check(snd_pcm_hw_params_set_buffer_size_near(pcm_, hw, &buffer), "buffer size refused");
  check(snd_pcm_hw_params(pcm_, hw), "configuration refused");
  rate_ = r;
  channels_ = open_channels;
  period_ = static_cast<unsigned>(period);
  if (dir == Direction::kPlayback) {
    // Start once two periods are queued, not on the first frame: a period
    // of headroom against the capture loop's jitter.
    snd_pcm_sw_params_t* sw = nullptr;
    snd_pcm_sw_params_alloca(&sw);
    check(snd_pcm_sw_params_current(pcm_, sw), "no software configuration");
    check(snd_pcm_sw_params_set_start_threshold(pcm_, sw, 2 * period), "start threshold refused");
    check(snd_pcm_sw_params(pcm_, sw), "software configuration refused");
  } else {
    // A prepared capture is never ready to poll: start it, or waiting for
    // its first frames waits for ever.
    check(snd_pcm_start(pcm_), "cannot start");
  }
}

AlsaPcm::~AlsaPcm() {
  if (pcm_) {
    // Captured frames nobody will read are dropped: draining a capture waits
    // for the device, forever when it has stalled. Playback is drained so
    // the last chirp is heard.
    if (dir_ == Direction::kCapture) snd_pcm_drop(pcm_);
    else snd_pcm_drain(pcm_);
    snd_pcm_close(pcm_);
  }
}

size_t AlsaPcm::Read(std::span<int16_t> out) {
  const auto frames = static_cast<snd_pcm_uframes_t>(std::min<size_t>(out.size() / channels_, period_));
  const int ready = snd_pcm_wait(pcm_, 100);
  if (ready == 0 || ready == -EINTR) return 0;  // nothing yet, or a signal (a stop request): not an xrun
  const snd_pcm_sframes_t n = ready < 0 ? ready : snd_pcm_readi(pcm_, out.data(), frames);
  if (n >= 0) return static_cast<size_t>(n);
  if (n == -EAGAIN || n == -EINTR) return 0;
  ++xruns_;  // -EPIPE overrun, -ESTRPIPE suspend: recover and go on
  int err = snd_pcm_recover(pcm_, static_cast<int>(n), 1);
  if (err < 0) Fail("read failed and could not recover", err);
  // Recovery leaves the capture prepared, not running.
  if ((err = snd_pcm_start(pcm_)) < 0) Fail("cannot restart after an overrun", err);
  return 0;
}

void AlsaPcm::Write(std::span<const int16_t> in) {
  size_t done = 0;
  const size_t frames = in.size() / channels_;
  while (done < frames) {
    const snd_pcm_sframes_t n = snd_pcm_writei(pcm_, in.data() + done * channels_, frames - done);
    if (n >= 0) {
      done += static_cast<size_t>(n);
      continue;
    }
    if (n == -EAGAIN || n == -EINTR) continue;
    ++xruns_;
    const int err = snd_pcm_recover(pcm_, static_cast<int>(n), 1);
    if (err < 0) Fail("write failed and could not recover", err);
  }
}

}  // namespace shoal::audio
