// shoal-audio: real microphones on the sensor topic. See audio_service.h.
#include <cmath>

#include "services/audio/audio_service.h"
#include "services/common/main_util.h"
#include "services/common/service.h"

namespace {

shoal::acoustics::Band ParseBand(const std::string& flag, const std::string& text) {
  try {
    return shoal::acoustics::ParseBand(text);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(flag + " " + e.what());
  }
}

}  // namespace

int main(int argc, char** argv) {
  using namespace shoal;
  CLI::App app("Microphones and speaker as a DDS participant: ALSA capture -> listener -> this robot's sensor readings "
               "(tagged hardware); plays its chirp",
               "shoal-audio");
  audio::AudioOptions o;
  std::string leader, own;
  service::DdsOptions dds;
  app.add_option("--id", o.robot_id, "Robot id whose readings these are")->required();
  app.add_option("--capture", o.capture, "ALSA capture device (two channels: left, right ear), e.g. hw:1,0");
  app.add_option("--playback", o.playback, "ALSA playback device for this robot's chirp (default: none)");
  app.add_option("--rate", o.sample_rate, "Sample rate, Hz (default 11025; the device's nearest is used and logged)");
  app.add_option("--leader-band", leader, "The leader's band, LO-HI Hz (default: from the console's band plan)");
  app.add_option("--band", own, "This robot's own band, LO-HI Hz (default: from the console's band plan)");
  app.add_option("--assignment-timeout", o.assignment_timeout_s, "Wait this long for the console's band plan, s (default 10)");
  app.add_option("--chirp-s", o.chirp.duration, "Chirp length, s (default 0.4)");
  app.add_option("--period-s", o.chirp.period, "Chirp period, s (default 1)");
  app.add_option("--ramp-s", o.chirp.ramp, "Chirp fade in and out, s (default 0.02)");
  app.add_option("--amplitude", o.chirp.amplitude, "Chirp amplitude, of full scale (default 0.5)");
  app.add_option("--near-field", o.near_field, "The world's near_field_m, for the calibration (default 0.1)");
  app.add_option("--update-hz", o.listener.update_hz, "Listener updates per second (default 4)");
  app.add_option("--average-s", o.listener.average_s, "Listener running average, s (default 1)");
  app.add_option("--seconds", o.seconds, "Stop after this much audio (default: run until stopped)");
  app.add_flag("--pace", o.pace, "Pace reads to real time (for devices without a clock, like files)");
  app.add_option("--stall-timeout", o.stall_timeout_s, "Give up when the capture delivers nothing this long, s (default 2)");
  app.add_flag("--quiet", o.quiet, "Log only errors");
  service::AddDdsOptions(app, &dds);
  return service::ServiceMain(app, argc, argv, [&] {
    if (!leader.empty()) o.leader_band = ParseBand("--leader-band", leader);
    if (!own.empty()) o.own_band = ParseBand("--band", own);
    service::InstallStopHandlers();
    auto participant = service::MakeParticipant(dds, "shoal-audio");
    const audio::AudioReport r = audio::RunAudio(o, *participant);
    return r.frames > 0 ? 0 : 1;
  });
}
