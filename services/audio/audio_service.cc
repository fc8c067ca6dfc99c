#include "services/audio/audio_service.h"

#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <thread>
#include <vector>

#include "common/acoustics/render.h"
#include "common/transport/topics.h"
#include "services/audio/alsa_pcm.h"
#include "services/common/service.h"

namespace shoal::audio {

AudioReport RunAudio(const AudioOptions& o, transport::Participant& dds) {
  const std::string who = "audio " + std::to_string(o.robot_id);
  acoustics::ListenerParams lp = o.listener;
  lp.sample_rate = o.sample_rate;
  lp.Validate();
  const unsigned hop = static_cast<unsigned>(std::lround(o.sample_rate / lp.update_hz));
  AlsaPcm capture(o.capture, AlsaPcm::Direction::kCapture, static_cast<unsigned>(std::lround(o.sample_rate)), 2,
                  std::max(64u, hop / 4));
  AudioReport report;
  report.rate = capture.rate();
  if (capture.rate() != static_cast<unsigned>(std::lround(o.sample_rate))) {
    service::Log(who, "capture device '" + o.capture + "' runs at " + std::to_string(capture.rate()) + " Hz, not " +
                          std::to_string(o.sample_rate) + " Hz: listening at its rate");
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
  std::vector<int16_t> in(static_cast<size_t>(capture.period()) * 2), out(capture.period());
  std::vector<float> left(capture.period()), right(capture.period()), tone(capture.period());
  const auto target = static_cast<uint64_t>(o.seconds * capture.rate());
  const auto t0 = std::chrono::steady_clock::now();
  auto last_data = t0;
  auto hz = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", v);
    return std::string(b);
  };
  if (!o.quiet)
    service::Log(who, "listening on '" + o.capture + "' at " + std::to_string(capture.rate()) + " Hz for " +
                          hz(o.leader_band.lo) + "-" + hz(o.leader_band.hi) + " Hz" +
                          (playback ? ", chirping on '" + o.playback + "'" : ""));
  while (!service::StopRequested() && (target == 0 || report.frames < target)) {
    size_t n = capture.Read(in);
    if (target > 0) n = std::min<size_t>(n, target - report.frames);
    const auto now = std::chrono::steady_clock::now();
    if (n == 0) {
      ++report.empty_reads;
      if (std::chrono::duration<double>(now - last_data).count() > o.stall_timeout_s)
        throw std::runtime_error("capture device '" + o.capture + "' delivered nothing for " +
                                 std::to_string(o.stall_timeout_s) + " s (stalled)");
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      continue;
    }
    last_data = now;
    for (size_t i = 0; i < n; ++i) {
      left[i] = static_cast<float>(in[2 * i]) / 32768.0f;
      right[i] = static_cast<float>(in[2 * i + 1]) / 32768.0f;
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
      for (size_t i = 0; i < n; ++i) out[i] = acoustics::ToPcm16(tone[i]);
      playback->Write(std::span<const int16_t>(out.data(), n));
    }
    report.frames += n;
    if (o.pace)
      std::this_thread::sleep_until(t0 + std::chrono::duration<double>(static_cast<double>(report.frames) / capture.rate()));
  }
  report.xruns = capture.xruns() + (playback ? playback->xruns() : 0);
  if (!o.quiet)
    service::Log(who, std::to_string(report.frames) + " frames, " + std::to_string(report.published) +
                          " readings published, " + std::to_string(report.held_back) + " held back (warming up or bad samples: " +
                          std::to_string(listener.non_finite_samples()) + " non-finite), " + std::to_string(report.xruns) +
                          " xruns recovered, " + std::to_string(report.empty_reads) + " empty reads");
  return report;
}

}  // namespace shoal::audio
