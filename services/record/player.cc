#include "services/record/player.h"

#include <algorithm>
#include <chrono>
#include <memory>
#include <stdexcept>
#include <thread>

#include "common/base/text.h"
#include "common/record/recording.h"
#include "common/record/samples.h"
#include "idl/proto/shoal/samples.pb.h"
#include "services/common/service.h"
#include "services/record/topic_list.h"

namespace shoal::record {
namespace {

template <class T>
constexpr bool kHasRobot = requires(const T& t) { t.robot_id; };

bool Has(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

std::string Fields(const msg::ActionCommand& a) {
  shoal::samples::ActionCommand m;
  m.ParseFromString(Encode(a));
  return m.ShortDebugString();
}

std::string Untimed(msg::ActionCommand c) {
  c.received_ns = c.answered_ns = 0;
  return Encode(c);
}

// One played topic: writes a recorded sample (false if it is not a wanted
// robot's or the writer refused it).
struct Publisher {
  msg::TypeId type;
  std::function<bool(const std::string& payload)> write;
  std::function<int()> matched;
};

class Player {
 public:
  Player(const PlayerOptions& o, transport::Participant& dds, std::stop_token stop)
      : o_(o), stop_(std::move(stop)), reader_(o.file),
        status_r_(dds.CreateReader(transport::topics::kRobotStatus)),
        action_signal_(std::make_shared<transport::Signal>()),
        action_r_(dds.CreateReader(transport::topics::kAction, action_signal_)) {
    for (const auto& n : ResolveTopics(o.topics, "topics")) WithTopic(n, [&](const auto& t) { AddPublisher(t, dds); });
  }

  ReplayResult Play() {
    if (pubs_.count("shoal/sensor")) WaitForReaders();
    const int64_t t_start = service::MonotonicNs();
    base_ = t_start;
    Sample s;
    while (!stop_.stop_requested() && reader_.Next(&s)) {
      const std::string& topic = reader_.topics()[s.topic].name;
      auto it = pubs_.find(topic);
      if (it == pubs_.end()) continue;
      if (first_time_ < 0) first_time_ = s.time_ns;
      last_time_ = s.time_ns;
      try {
        PlayOne(s, it->second);
      } catch (const std::runtime_error& e) {
        // A sample this shoal cannot decode: skipped, counted, named once.
        if (r_.undecodable++ == 0)
          r_.first_bad = "sample " + std::to_string(reader_.samples_read()) + " (" + topic + "): " + e.what();
      }
      Poll();
    }
    const int64_t t_end = service::MonotonicNs();
    // Answers to the last readings are still on their way, and the last
    // samples (the clock saying the world finished) still in the
    // middleware: a participant that goes at once can take them with it.
    // Not counted in the time played.
    WaitUntil(!o_.step && o_.check ? 1.0 : 0.5, [] { return false; });
    Poll();
    r_.seconds = static_cast<double>(t_end - t_start) * 1e-9;
    r_.recording_s = first_time_ < 0 ? 0.0 : static_cast<double>(last_time_ - first_time_) * 1e-9;
    r_.cut = reader_.cut();
    r_.samples_read = reader_.samples_read();
    return r_;
  }

  const std::map<TickKey, msg::ActionCommand>& answers() const { return answers_; }

 private:
  bool Wanted(uint32_t robot) const { return o_.robots.empty() || o_.robots.count(robot) > 0; }

  template <class Topic>
  void AddPublisher(const Topic& t, transport::Participant& dds) {
    using T = typename Topic::Type;
    auto w = std::make_shared<transport::Writer<T>>(dds.CreateWriter(t));
    Publisher p;
    p.type = msg::TypeOf<T>::id;
    p.write = [this, w](const std::string& payload) {
      T s = Decode<T>(payload);
      if constexpr (kHasRobot<T>)
        if (!Wanted(s.robot_id)) return false;
      if constexpr (std::is_same_v<T, msg::SensorReading>)
        if (o_.hardware) s.source = msg::SensorSource::kHardware;
      return w->Write(s);
    };
    p.matched = [w] { return w->matched(); };
    pubs_.emplace(t.name, std::move(p));
  }

  void Poll() {
    status_r_.ForEach([&](const msg::RobotStatus& s) {
      if (s.has_assignment && s.controller != "none") ready_.insert(s.robot_id);
    });
    action_r_.ForEach([&](const msg::ActionCommand& a) {
      if (Wanted(a.robot_id)) answers_.emplace(TickKey{a.robot_id, a.tick}, a);
    });
  }

  bool WaitUntil(double seconds, const std::function<bool()>& done) {
    const int64_t end = service::MonotonicNs() + static_cast<int64_t>(seconds * 1e9);
    while (!done() && !stop_.stop_requested() && service::MonotonicNs() < end) {
      action_signal_->WaitFor(std::chrono::milliseconds(2));
      Poll();
    }
    return done();
  }

  void WaitForReaders() {
    const Publisher& sensor = pubs_.at("shoal/sensor");
    if (WaitUntil(o_.match_wait_s, [&] { return sensor.matched() >= o_.readers; })) return;
    const std::string what = std::to_string(sensor.matched()) + " of the " + std::to_string(o_.readers) +
                             " reader(s) of shoal/sensor asked for matched in " + TextNumber(o_.match_wait_s) + " s";
    if (o_.step) throw std::runtime_error("--step: " + what);
    o_.say(what + "; playing anyway");
  }

  void PlayOne(const Sample& s, const Publisher& pub) {
    std::optional<msg::SensorReading> reading;
    if (pub.type == msg::TypeId::kSensorReading) {
      reading = Decode<msg::SensorReading>(s.payload);
      if (!Wanted(reading->robot_id)) return;
      Gate(reading->robot_id);
    }
    if (o_.rate > 0 && !o_.step) Pace(s.time_ns);
    if (pub.write(s.payload)) ++r_.played;
    if (!reading) return;
    ++r_.readings;
    if (!o_.step) return;
    if (deaf_.count(reading->robot_id)) {
      ++r_.unanswered;
      return;
    }
    Step(*reading, pub, s.payload);
  }

  // As a world does: a robot's first reading waits for it to have an
  // assignment and a controller (what it would have had live). The wait is
  // not recorded time: the pace starts again after it.
  void Gate(uint32_t robot) {
    if (!gated_.insert(robot).second) return;
    const int64_t before = service::MonotonicNs();
    if (!WaitUntil(o_.match_wait_s, [&] { return ready_.count(robot) > 0; })) {
      ++r_.ungated;
      deaf_.insert(robot);
      o_.say("robot " + std::to_string(robot) + " has no assignment and controller after " +
             TextNumber(o_.match_wait_s) + " s; playing anyway" + (o_.step ? ", without waiting for it" : ""));
    }
    const int64_t waited = service::MonotonicNs() - before;
    r_.waited_s += static_cast<double>(waited) * 1e-9;
    base_ += waited;
  }

  void Pace(int64_t recorded_ns) {
    const int64_t due = base_ + static_cast<int64_t>(static_cast<double>(recorded_ns - first_time_) / o_.rate);
    while (!stop_.stop_requested() && service::MonotonicNs() < due) {
      const int64_t left = due - service::MonotonicNs();
      std::this_thread::sleep_for(std::chrono::nanoseconds(std::min<int64_t>(left, 5'000'000)));
      Poll();
    }
  }

  // --step waits only for robots that answer: one that never reported
  // ready, or left three readings in a row unanswered, plays on without
  // waiting (else each of its readings would cost the whole re-send budget).
  void Step(const msg::SensorReading& reading, const Publisher& pub, const std::string& payload) {
    const TickKey key{reading.robot_id, reading.tick};
    for (int tries = 0; !WaitUntil(o_.answer_wait_s, [&] { return answers_.count(key) > 0; });) {
      if (stop_.stop_requested()) return;
      if (++tries > o_.resends) {
        ++r_.unanswered;
        if (++missed_in_a_row_[reading.robot_id] == 3) {
          deaf_.insert(reading.robot_id);
          o_.say("robot " + std::to_string(reading.robot_id) + " left 3 readings in a row unanswered (tick " +
                 std::to_string(reading.tick) + "); playing on without waiting for it");
        }
        return;
      }
      ++r_.resent;  // best effort: the reading or its answer was lost
      pub.write(payload);
    }
    missed_in_a_row_[reading.robot_id] = 0;
  }

  const PlayerOptions& o_;
  std::stop_token stop_;
  RecordingReader reader_;
  std::map<std::string, Publisher> pubs_;
  transport::Reader<msg::RobotStatus> status_r_;
  std::shared_ptr<transport::Signal> action_signal_;
  transport::Reader<msg::ActionCommand> action_r_;
  std::map<TickKey, msg::ActionCommand> answers_;
  std::set<uint32_t> ready_, gated_, deaf_;
  std::map<uint32_t, int> missed_in_a_row_;
  int64_t base_ = 0, first_time_ = -1, last_time_ = 0;  // wall time `base_` plays recorded time `first_time_`
  ReplayResult r_;
};

}  // namespace

std::vector<std::string> ChooseTopics(const std::set<std::string>& recorded, const std::vector<std::string>& requested,
                                      bool secure, bool listens, bool step, const std::string& file) {
  std::vector<std::string> names;
  if (requested.empty()) {
    const std::vector<std::string> inputs =
        secure ? std::vector<std::string>{"shoal/sensor", "shoal/world_clock"}
               : std::vector<std::string>{"shoal/sensor", "shoal/world_clock", "shoal/formation", "shoal/controller"};
    for (const auto& n : inputs)
      if (recorded.count(n)) names.push_back(n);
    if (names.empty())
      throw std::invalid_argument(file + ": records none of the robots' inputs (sensor, world_clock, formation, "
                                  "controller); give --topics");
  } else {
    names = requested;
    for (const auto& n : names)
      if (!recorded.count(n)) throw std::invalid_argument("--topics " + n + ": " + file + " has no samples of it");
  }
  // Played back too, the robots' actions and statuses would be heard by
  // the replay itself, which would compare the recording with itself.
  for (const char* own : {"shoal/action", "shoal/robot_status"})
    if (listens && Has(names, own))
      throw std::invalid_argument(std::string("--topics ") + own +
                                  ": --step and --check listen to the robots on it; leave it out of what is played");
  if (step && !Has(names, "shoal/sensor"))
    throw std::invalid_argument("--step: paces by the sensor topic, which is not replayed");
  return names;
}

std::map<TickKey, std::string> RecordedActions(const std::string& file, const std::set<uint32_t>& robots) {
  RecordingReader pass(file);
  int action_topic = -1;
  for (size_t i = 0; i < pass.topics().size(); ++i)
    if (pass.topics()[i].name == "shoal/action") action_topic = static_cast<int>(i);
  if (action_topic < 0) throw std::invalid_argument("--check: " + file + " has no shoal/action samples to compare with");
  std::map<TickKey, std::string> expected;
  Sample s;
  while (pass.Next(&s)) {
    if (static_cast<int>(s.topic) != action_topic) continue;
    try {
      const auto a = Decode<msg::ActionCommand>(s.payload);
      if (robots.empty() || robots.count(a.robot_id)) expected.emplace(TickKey{a.robot_id, a.tick}, s.payload);
    } catch (const std::runtime_error&) {
      // counted when the replay itself meets it
    }
  }
  return expected;
}

CheckResult CompareActions(const std::map<TickKey, std::string>& recorded,
                           const std::map<TickKey, msg::ActionCommand>& answers, size_t shown) {
  CheckResult c;
  c.recorded = recorded.size();
  for (const auto& [key, want] : recorded) {
    auto a = answers.find(key);
    if (a == answers.end()) {
      ++c.missing;
      continue;
    }
    const auto wanted = Decode<msg::ActionCommand>(want);
    if (Untimed(a->second) == Untimed(wanted)) {
      ++c.same;
    } else if (++c.differ <= shown) {
      c.differences.push_back("robot " + std::to_string(key.first) + " tick " + std::to_string(key.second) +
                              ":\n  recorded " + Fields(wanted) + "\n  replayed " + Fields(a->second));
    }
  }
  for (const auto& [key, a] : answers)
    if (!recorded.count(key)) ++c.extra;
  return c;
}

void PlayerOptions::Validate() const {
  if (!(rate == 0 || (rate >= 0.001 && rate <= 1000)))
    throw std::invalid_argument("--rate " + TextNumber(rate) + ": expected 0 (as fast as it goes) or 0.001..1000");
  if (readers < 1) throw std::invalid_argument("--readers " + std::to_string(readers) + ": expected >= 1");
}

ReplayResult Replay(const PlayerOptions& o, transport::Participant& dds, std::stop_token stop) {
  o.Validate();
  std::map<TickKey, std::string> expected;
  if (o.check) expected = RecordedActions(o.file, o.robots);
  Player player(o, dds, std::move(stop));
  ReplayResult r = player.Play();
  if (o.check) r.check = CompareActions(expected, player.answers());
  return r;
}

}  // namespace shoal::record
