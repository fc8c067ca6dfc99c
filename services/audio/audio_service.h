// shoal-audio, the hardware driver (services/README.md, "Real microphones"):
// two microphone channels from ALSA, the listener on them, and the leader's
// band power published as this robot's sensor reading on the same topic the
// world publishes, tagged as hardware — so a robot process runs unchanged
// whether the world or real microphones feed it. It also plays this robot's
// own chirp once a period.
//
// Readings are calibrated with the world's constant (ReferencePower), so
// that rendered or recorded audio of a scene reads what the world would.
// Updates the listener marks invalid (warming up, non-finite samples) are
// held back and counted, never sent as zeros; xruns are recovered and
// counted; a capture that delivers nothing for stall_timeout_s is an error.
#pragma once

#include <cstdint>
#include <stop_token>
#include <string>

#include "common/acoustics/band_plan.h"
#include "common/acoustics/chirp.h"
#include "common/acoustics/listener.h"
#include "common/transport/transport.h"
#include "services/common/service.h"

namespace shoal::audio {

struct AudioOptions {
  uint32_t robot_id = 1;
  std::string capture = "default";  // ALSA device names
  std::string playback;             // empty: do not chirp
  unsigned left_channel = 1, right_channel = 2;  // of the capture, from 1: the ears
  double sample_rate = 11025;
  // What this robot listens for and what it chirps; {0, 0}: from the band
  // plan the console publishes with the formation assignments (its own
  // band, and its leader's), waiting up to assignment_timeout_s for them.
  acoustics::Band leader_band{0, 0};
  acoustics::Band own_band{0, 0};
  double assignment_timeout_s = 10;
  acoustics::ChirpParams chirp;          // duration, period, ramp, amplitude
  acoustics::ListenerParams listener;
  double near_field = 0.1;   // m: the world's, for the calibration
  double seconds = 0;        // of audio to process; 0: until stopped
  bool pace = false;         // sleep to real time (devices without a clock, like files)
  double stall_timeout_s = 2;
  bool quiet = false;
};

struct AudioReport {
  uint64_t frames = 0, published = 0, held_back = 0, empty_reads = 0;
  uint64_t capture_xruns = 0, playback_xruns = 0;
  unsigned rate = 0;
};

// Run: Runs until stopped, `seconds` of audio or a stalled capture; throws
// std::runtime_error naming the device or the missing band plan.
using AudioService = service::Service<AudioOptions, AudioReport>;

}  // namespace shoal::audio

namespace shoal::service {

template <>
audio::AudioReport Service<audio::AudioOptions, audio::AudioReport>::Run(std::stop_token stop);

}  // namespace shoal::service
