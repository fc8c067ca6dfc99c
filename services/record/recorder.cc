#include "services/record/recorder.h"

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <thread>

#include "common/base/text.h"
#include "common/record/recording.h"
#include "common/record/samples.h"
#include "services/common/service.h"
#include "services/record/topic_list.h"

namespace shoal::record {
namespace {

// One topic's reader. The middleware's thread never waits for the main
// one: that thread takes while holding `mu` (Fast DDS holds a lock of its
// own through the callback, and a callback that waited for `mu` deadlocked
// the recorder once in eight runs); a callback that finds `mu` taken leaves
// `pending` for the main thread to take up.
struct Tap {
  std::mutex mu;
  std::atomic<bool> pending{false};
  std::function<void()> drain;  // set once the reader exists

  void FromMiddleware() {
    std::unique_lock lock(mu, std::try_to_lock);
    if (!lock.owns_lock() || !drain) {
      pending = true;
      return;
    }
    drain();
  }
  // At the start (samples that came before `drain` was set), now and then, and at the end.
  void FromMain() {
    do {
      std::lock_guard lock(mu);
      pending = false;
      if (drain) drain();
    } while (pending.exchange(false));
  }
};

class Recorder {
 public:
  Recorder(const RecorderOptions& o, transport::Participant& dds)
      : o_(o), topics_(Topics(o.topics)), writer_(o.out, Header(o, dds, topics_), o.force) {
    // A reader that cannot be made (a permission refused) throws here, and a
    // throwing constructor runs no destructor: the drains already set are
    // cleared before the readers made so far go.
    try {
      for (uint32_t i = 0; i < topics_.size(); ++i) Tap(i, dds);
    } catch (...) {
      Unhook();
      throw;
    }
    // Samples that came before a tap had its drain (transient local ones).
    for (auto& tap : taps_) tap->FromMain();
  }
  // Every drain is cleared under its tap's lock (waiting for one under way)
  // before the readers go, so no callback reaches a reader that is going.
  ~Recorder() { Unhook(); }

  size_t topics() const { return topics_.size(); }

  RecorderResult Run(std::stop_token stop) {
    int64_t last_flush = start_, finished_at = 0;
    while (!stop.stop_requested()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      const int64_t now = service::MonotonicNs();
      WriteQueued();
      if (now - last_flush > 500'000'000) {
        for (auto& tap : taps_)
          if (tap->pending) tap->FromMain();
        writer_.Flush();
        last_flush = now;
      }
      if (o_.seconds > 0 && static_cast<double>(now - start_) * 1e-9 >= o_.seconds) break;
      // The last tick's actions and statuses come after the world says it finished.
      if (o_.until_finished && finished_ && finished_at == 0) finished_at = now;
      if (finished_at > 0 && now - finished_at > 1'000'000'000) break;
    }
    for (auto& tap : taps_) tap->FromMain();
    Unhook();
    WriteQueued();
    writer_.Close();
    return {writer_.samples(), writer_.bytes(), static_cast<double>(service::MonotonicNs() - start_) * 1e-9};
  }

 private:
  static std::vector<RecordedTopic> Topics(const std::vector<std::string>& names) {
    std::vector<RecordedTopic> topics;
    for (const auto& n : ResolveTopics(names, "topics"))
      WithTopic(n, [&](const auto& t) {
        topics.push_back({t.name, msg::TypeOf<typename std::decay_t<decltype(t)>::Type>::id});
      });
    return topics;
  }

  static proto::RecordingHeader Header(const RecorderOptions& o, transport::Participant& dds,
                                       const std::vector<RecordedTopic>& topics) {
    proto::RecordingHeader header = MakeHeader(topics);
    header.set_recorder(o.recorder);
    header.set_domain(o.domain);
    header.set_dds(transport::BackendName(dds.backend()));
    header.set_note(o.note);
    return header;
  }

  void Tap(uint32_t i, transport::Participant& dds) {
    taps_.push_back(std::make_unique<struct Tap>());
    struct Tap* raw = taps_.back().get();
    WithTopic(topics_[i].name, [&](const auto& t) {
      using T = typename std::decay_t<decltype(t)>::Type;
      auto signal = std::make_shared<transport::Signal>([raw] { raw->FromMiddleware(); });
      auto reader = std::make_shared<transport::Reader<T>>(dds.CreateReader(t, signal));
      readers_.push_back(reader);
      std::lock_guard lock(raw->mu);
      raw->drain = [this, reader = reader.get(), i] {
        reader->ForEach([&](const T& s) {
          Sample rs{i, service::MonotonicNs() - start_, Encode(s)};
          if constexpr (std::is_same_v<T, msg::WorldClock>)
            if (s.state == msg::WorldState::kFinished) finished_ = true;
          std::lock_guard q(queue_mu_);
          queue_.push_back(std::move(rs));
        });
      };
    });
  }

  void Unhook() {
    for (auto& tap : taps_) {
      std::lock_guard lock(tap->mu);
      tap->drain = nullptr;
    }
  }

  void WriteQueued() {
    {
      std::lock_guard q(queue_mu_);
      batch_.swap(queue_);
    }
    for (const auto& s : batch_) writer_.Add(s.topic, s.time_ns, s.payload);
    batch_.clear();
  }

  const RecorderOptions& o_;
  const std::vector<RecordedTopic> topics_;
  RecordingWriter writer_;
  const int64_t start_ = service::MonotonicNs();
  std::mutex queue_mu_;
  std::vector<Sample> queue_, batch_;
  std::atomic<bool> finished_{false};
  // Declared before the readers, so that the readers are destroyed first.
  std::vector<std::unique_ptr<struct Tap>> taps_;
  std::vector<std::shared_ptr<void>> readers_;
};

}  // namespace

RecorderResult RecordSession(const RecorderOptions& o, transport::Participant& dds, std::stop_token stop) {
  Recorder recorder(o, dds);
  o.say("recording " + std::to_string(recorder.topics()) + " topic(s) on domain " + std::to_string(o.domain) + " to " +
        o.out + (o.until_finished ? ", until the world finishes" : "") +
        (o.seconds > 0 ? ", for at most " + TextNumber(o.seconds) + " s" : ""));
  return recorder.Run(std::move(stop));
}

}  // namespace shoal::record
