// shoal-audio: real microphones on the sensor topic. See audio_service.h.
#include <cmath>
#include <optional>

#include "common/config/config.h"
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

// Settings the command line did not give come from the scenario: this
// robot's devices from audio.device, the chirp and listener from
// formation.acoustics, the near field from formation.sim, the domain and
// keystore from distributed.
void FromScenario(const std::string& path, const CLI::App& app, shoal::audio::AudioOptions* o,
                  shoal::service::DdsOptions* dds) {
  using namespace shoal;
  config::LoadedScenario s = config::LoadScenario(path);
  const config::Source src = *s.source;
  const proto::AudioConfig& audio = s.msg.audio();
  const config::Source asrc = src.Nested(s.msg, "audio");
  auto given = [&](const char* flag) { return app.count(flag) > 0; };
  const proto::AudioDeviceConfig* dev = nullptr;
  std::optional<config::Source> dsrc;
  for (int i = 0; i < audio.device_size(); ++i) {
    const proto::AudioDeviceConfig& d = audio.device(i);
    const config::Source here = asrc.Nested(audio, "device", i);
    if (!d.has_robot_id()) here.Fail(d, "capture", "device: robot_id: expected the id of the robot it belongs to");
    if (d.robot_id() == 0) here.Fail(d, "robot_id", "robot_id = 0: expected >= 1 (0 is the leader, piloted by the console)");
    if (d.robot_id() != o->robot_id) continue;
    if (dev) here.Fail(d, "robot_id", "robot_id = " + std::to_string(d.robot_id()) + ": a second device for this robot");
    dev = &d;
    dsrc = here;
  }
  if (!dev && !given("--capture"))
    throw config::ConfigError(asrc.Where(audio, "device") + ": audio has no device { robot_id: " +
                              std::to_string(o->robot_id) + " capture: \"...\" }: add one or give --capture");
  if (dev) {
    if (!given("--capture")) {
      if (dev->capture().empty())
        dsrc->Fail(*dev, "robot_id", "device of robot " + std::to_string(o->robot_id) + ": capture: expected an ALSA device name");
      o->capture = dev->capture();
    }
    if (!given("--playback")) o->playback = dev->playback();
    if (!given("--left-channel")) o->left_channel = dev->left_channel();
    if (!given("--right-channel")) o->right_channel = dev->right_channel();
    if (o->left_channel < 1 || o->right_channel < 1 || o->left_channel == o->right_channel)
      dsrc->Fail(*dev, "left_channel", "left_channel, right_channel = " + std::to_string(o->left_channel) + ", " +
                                           std::to_string(o->right_channel) + ": expected two different channels, counted from 1");
  }
  if (!(audio.stall_timeout_s() > 0)) asrc.Fail(audio, "stall_timeout_s", "stall_timeout_s: expected > 0");
  if (!(audio.assignment_timeout_s() > 0)) asrc.Fail(audio, "assignment_timeout_s", "assignment_timeout_s: expected > 0");
  if (!given("--stall-timeout")) o->stall_timeout_s = audio.stall_timeout_s();
  if (!given("--assignment-timeout")) o->assignment_timeout_s = audio.assignment_timeout_s();
  const proto::FormationConfig& f = s.msg.formation();
  const proto::AcousticsConfig& a = f.acoustics();
  if (!given("--rate")) o->sample_rate = a.sample_rate_hz();
  if (!given("--chirp-s")) o->chirp.duration = a.chirp_s();
  if (!given("--period-s")) o->chirp.period = a.chirp_period_s();
  if (!given("--ramp-s")) o->chirp.ramp = a.ramp_s();
  if (!given("--amplitude")) o->chirp.amplitude = a.amplitude();
  if (!given("--update-hz")) o->listener.update_hz = a.update_hz();
  if (!given("--average-s")) o->listener.average_s = a.average_s();
  if (!given("--near-field")) o->near_field = f.sim().near_field_m();
  const config::DistributedParams d = config::ToDistributedParams(s.msg.distributed(), src.Nested(s.msg, "distributed"));
  service::TakeScenarioDds(given("--domain"), d.domain, d.security, d.security_where, dds);
  // The same checks the world makes of these settings, located in the file.
  const config::Source fsrc = src.Nested(s.msg, "formation");
  (void)config::ToFormationParams(f, fsrc);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace shoal;
  CLI::App app("Microphones and speaker as a DDS participant: ALSA capture -> listener -> this robot's sensor readings "
               "(tagged hardware); plays its chirp",
               "shoal-audio");
  audio::AudioOptions o;
  std::string leader, own, scenario;
  service::DdsOptions dds;
  app.add_option("--id", o.robot_id, "Robot id whose readings these are")->required();
  app.add_option("--scenario", scenario,
                 "Take this robot's devices (audio.device), the chirp and listener (formation.acoustics), the domain and keystore "
                 "from this scenario; flags given win");
  app.add_option("--capture", o.capture, "ALSA capture device (two channels: left, right ear), e.g. hw:1,0");
  app.add_option("--left-channel", o.left_channel, "Capture channel of the left ear, from 1")->capture_default_str();
  app.add_option("--right-channel", o.right_channel, "Capture channel of the right ear, from 1")->capture_default_str();
  app.add_option("--playback", o.playback, "ALSA playback device for this robot's chirp (default: none)");
  app.add_option("--rate", o.sample_rate, "Sample rate, Hz (the device's nearest is used and logged)")->capture_default_str();
  app.add_option("--leader-band", leader, "The leader's band, LO-HI Hz (default: from the console's band plan)");
  app.add_option("--band", own, "This robot's own band, LO-HI Hz (default: from the console's band plan)");
  app.add_option("--assignment-timeout", o.assignment_timeout_s, "Wait this long for the console's band plan, s")->capture_default_str();
  app.add_option("--chirp-s", o.chirp.duration, "Chirp length, s")->capture_default_str();
  app.add_option("--period-s", o.chirp.period, "Chirp period, s")->capture_default_str();
  app.add_option("--ramp-s", o.chirp.ramp, "Chirp fade in and out, s")->capture_default_str();
  app.add_option("--amplitude", o.chirp.amplitude, "Chirp amplitude, of full scale")->capture_default_str();
  app.add_option("--near-field", o.near_field, "The world's near_field_m, for the calibration")->capture_default_str();
  app.add_option("--update-hz", o.listener.update_hz, "Listener updates per second")->capture_default_str();
  app.add_option("--average-s", o.listener.average_s, "Listener running average, s")->capture_default_str();
  app.add_option("--seconds", o.seconds, "Stop after this much audio (default: run until stopped)");
  app.add_flag("--pace", o.pace, "Pace reads to real time (for devices without a clock, like files)");
  app.add_option("--stall-timeout", o.stall_timeout_s, "Give up when the capture delivers nothing this long, s")->capture_default_str();
  app.add_flag("--quiet", o.quiet, "Log only errors");
  service::AddDdsOptions(app, &dds);
  return service::ServiceMain(app, argc, argv, [&] {
    if (!scenario.empty()) FromScenario(scenario, app, &o, &dds);
    if (!leader.empty()) o.leader_band = ParseBand("--leader-band", leader);
    if (!own.empty()) o.own_band = ParseBand("--band", own);
    service::StopOnSignal stop;
    auto participant = service::MakeParticipant(dds, "shoal-audio");
    const audio::AudioReport r = audio::AudioService(o, *participant).Run(stop.token());
    return r.frames > 0 ? service::kExitOk : service::kExitFailure;
  });
}
