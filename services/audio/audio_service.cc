#include "services/audio/audio_service.h"

#include <algorithm>
#include <chrono>
#include <map>
#include <cstdio>
#include <stdexcept>
#include <thread>
#include <vector>

#include "common/acoustics/render.h"
#include "common/transport/topics.h"
#include "services/audio/alsa_pcm.h"
#include "services/common/service.h"

namespace shoal::audio {

namespace {

std::string Number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

// The bands the console published for this robot and its leader.
void BandsFromAssignments(AudioOptions& o, transport::Participant& dds, const std::stop_token& stop) {
  auto signal = std::make_shared<transport::Signal>();
  auto reader = dds.CreateReader(transport::topics::kFormation, signal);
  std::map<uint32_t, msg::FormationAssignment> seen;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.assignment_timeout_s);
  for (;;) {
    reader.ForEach([&](const msg::FormationAssignment& a) { seen[a.robot_id] = a; });
    const auto self = seen.find(o.robot_id);
    if (self != seen.end()) {
      const msg::FormationAssignment& a = self->second;
      if (!(a.band_high_hz > a.band_low_hz))
        throw std::runtime_error("the console published no band for robot " + std::to_string(o.robot_id) +
                                 " (its band plan does not fit the formation): give --leader-band and --band");
      const auto leader = a.leader_id >= 0 ? seen.find(static_cast<uint32_t>(a.leader_id)) : seen.end();
      if (a.leader_id < 0) throw std::runtime_error("robot " + std::to_string(o.robot_id) + " follows nobody: nothing to listen for");
      if (leader != seen.end()) {
        if (!(leader->second.band_high_hz > leader->second.band_low_hz))
          throw std::runtime_error("the console published no band for robot " + std::to_string(a.leader_id) +
                                   ", the leader: give --leader-band");
        if (o.own_band.hi <= 0) o.own_band = {a.band_low_hz, a.band_high_hz};
        if (o.leader_band.hi <= 0) o.leader_band = {leader->second.band_low_hz, leader->second.band_high_hz};
        return;
      }
    }
    if (stop.stop_requested()) throw std::runtime_error("stopped while waiting for the formation assignment");
    if (std::chrono::steady_clock::now() > deadline)
      throw std::runtime_error("no formation assignment with bands for robot " + std::to_string(o.robot_id) +
                               " (and its leader) within " + Number(o.assignment_timeout_s) +
                               " s: is shoal-console running on this domain? Or give --leader-band and --band");
    signal->WaitFor(std::chrono::milliseconds(100));
  }
}

}  // namespace

}  // namespace shoal::audio

namespace shoal::service {

using namespace shoal::audio;

template <>
audio::AudioReport Service<audio::AudioOptions, audio::AudioReport>::Run(std::stop_token stop) {
  AudioOptions o = options_;
  transport::Participant& dds = dds_;
  if (o.leader_band.hi <= 0 || o.own_band.hi <= 0) BandsFromAssignments(o, dds, stop);
  const std::string who = "audio " + std::to_string(o.robot_id);
  acoustics::ListenerParams lp = o.listener;
  lp.sample_rate = o.sample_rate;
  lp.Validate();
  const unsigned hop = static_cast<unsigned>(std::lround(o.sample_rate / lp.update_hz));
  if (o.left_channel < 1 || o.right_channel < 1 || o.left_channel == o.right_channel)
    throw std::invalid_argument("left and right channel = " + std::to_string(o.left_channel) + ", " +
                                std::to_string(o.right_channel) + ": expected two different channels, counted from 1");
  AlsaPcm capture(o.capture, AlsaPcm::Direction::kCapture, static_cast<unsigned>(std::lround(o.sample_rate)),
                  std::max(o.left_channel, o.right_channel), std::max(64u, hop / 4));
  AudioReport report;
  report.rate = capture.rate();
  const unsigned ch = capture.channels(), li = o.left_channel - 1, ri = o.right_channel - 1;
  if (ch != 2 || li != 0)
    service::Log(who, "capture device '" + o.capture + "' opens with " + std::to_string(ch) + " channels: channel " +
                          std::to_string(o.left_channel) + " is the left ear, channel " + std::to_string(o.right_channel) +
                          " the right" + (ch > 2 ? ", the rest are ignored" : ""));
  if (capture.rate() != static_cast<unsigned>(std::lround(o.sample_rate))) {
    service::Log(who, "capture device '" + o.capture + "' runs at " + std::to_string(capture.rate()) + " Hz, not " +
                          Number(o.sample_rate) + " Hz: listening at its rate");
    lp.sample_rate = capture.rate();
  }
  acoustics::Listener listener(lp, {o.leader_band});
  acoustics::ChirpParams own = o.chirp;
  own.sample_rate = lp.sample_rate;
  own.f_start = o.own_band.lo;
  own.f_end = o.own_band.hi;
  acoustics::ChirpParams lead = own;
  lead.f_start = o.leader_band.lo;
  lead.f_end = o.leader_band.hi;
  const double reference = acoustics::ReferencePower(lead, o.near_field);
  std::unique_ptr<AlsaPcm> playback;
  std::unique_ptr<acoustics::ChirpSource> chirp;
  if (!o.playback.empty()) {
    playback = std::make_unique<AlsaPcm>(o.playback, AlsaPcm::Direction::kPlayback, capture.rate(), 1, capture.period());
    if (playback->rate() != capture.rate())
      throw std::runtime_error("playback device '" + o.playback + "' runs at " + std::to_string(playback->rate()) +
                               " Hz, capture at " + std::to_string(capture.rate()) + " Hz: give both the same rate");
    chirp = std::make_unique<acoustics::ChirpSource>(own);
  }
  auto writer = dds.CreateWriter(transport::topics::kSensor);
  const unsigned out_ch = playback ? playback->channels() : 1;  // the chirp goes to every channel
  std::vector<int16_t> in(static_cast<size_t>(capture.period()) * ch), out(static_cast<size_t>(capture.period()) * out_ch);
  std::vector<float> left(capture.period()), right(capture.period()), tone(capture.period());
  const auto target = static_cast<uint64_t>(o.seconds * capture.rate());
  const auto t0 = std::chrono::steady_clock::now();
  auto last_data = t0;
  if (!o.quiet)
    service::Log(who, "listening on '" + o.capture + "' at " + std::to_string(capture.rate()) + " Hz for " +
                          Number(o.leader_band.lo) + "-" + Number(o.leader_band.hi) + " Hz" +
                          (playback ? ", chirping on '" + o.playback + "'" : ""));
  while (!stop.stop_requested() && (target == 0 || report.frames < target)) {
    size_t n = capture.Read(in);
    if (target > 0) n = std::min<size_t>(n, target - report.frames);
    const auto now = std::chrono::steady_clock::now();
    if (n == 0) {
      ++report.empty_reads;
      if (std::chrono::duration<double>(now - last_data).count() > o.stall_timeout_s)
        throw std::runtime_error("capture device '" + o.capture + "' delivered nothing for " + Number(o.stall_timeout_s) +
                                 " s (stalled) after " + std::to_string(report.frames) + " frames, " +
                                 std::to_string(report.published) + " readings published, " +
                                 std::to_string(capture.xruns()) + " capture xruns recovered");
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      continue;
    }
    last_data = now;
    for (size_t i = 0; i < n; ++i) {
      left[i] = static_cast<float>(in[ch * i + li]) / 32768.0f;
      right[i] = static_cast<float>(in[ch * i + ri]) / 32768.0f;
    }
    listener.Push(std::span<const float>(left.data(), n), std::span<const float>(right.data(), n),
                  [&](const acoustics::ListenerUpdate& u) {
                    if (!u.valid) {
                      ++report.held_back;
                      return;
                    }
                    msg::SensorReading r{};
                    r.robot_id = o.robot_id;
                    r.tick = u.index;
                    r.stamp_ns = service::NowNs();
                    r.left = u.bands[0].left / reference;
                    r.right = u.bands[0].right / reference;
                    r.intensity = 0.5 * (r.left + r.right);
                    r.source = msg::SensorSource::kHardware;
                    writer.Write(r);
                    ++report.published;
                  });
    if (playback) {
      chirp->Render(static_cast<int64_t>(report.frames), std::span<float>(tone.data(), n));
      for (size_t i = 0; i < n; ++i) std::fill_n(out.begin() + static_cast<std::ptrdiff_t>(i * out_ch), out_ch, acoustics::ToPcm16(tone[i]));
      playback->Write(std::span<const int16_t>(out.data(), n * out_ch));
    }
    report.frames += n;
    if (o.pace)
      std::this_thread::sleep_until(t0 + std::chrono::duration<double>(static_cast<double>(report.frames) / capture.rate()));
  }
  report.capture_xruns = capture.xruns();
  report.playback_xruns = playback ? playback->xruns() : 0;
  if (!o.quiet)
    service::Log(who, std::to_string(report.frames) + " frames, " + std::to_string(report.published) +
                          " readings published, " + std::to_string(report.held_back) + " held back (warming up or bad samples: " +
                          std::to_string(listener.non_finite_samples()) + " non-finite), " +
                          std::to_string(report.capture_xruns) + " capture xruns recovered, " +
                          std::to_string(report.playback_xruns) + " playback xruns recovered, " +
                          std::to_string(report.empty_reads) + " empty reads");
  return report;
}

}  // namespace shoal::service
