// shoal record / record inspect / replay: a session's samples to a file and
// back onto the domain (common/record). The sensor topic goes back out as a
// hardware source, so an unchanged shoal-robot runs on a recorded session as
// it would on microphones.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include <sys/resource.h>

#include "common/record/recording.h"
#include "common/record/samples.h"
#include "idl/proto/shoal/samples.pb.h"
#include "services/common/service.h"
#include "tools/shoal/commands.h"

namespace shoal::cli {
namespace {

using record::RecordedTopic;

// Calls f(topic) with each Topic<T> of topics.h, in its order, until f
// returns true; true if one did. The one list of topics here.
template <class F>
bool AnyTopic(F&& f) {
  using namespace transport::topics;
  return f(kSensor) || f(kAction) || f(kPose) || f(kLeaderCommand) || f(kWorldClock) || f(kFormation) ||
         f(kController) || f(kRobotStatus) || f(kMemory) || f(kLearnRequest) || f(kLearnStatus) || f(kFarmWorker) ||
         f(kRobotClaim) || f(kSensorBatch) || f(kActionBatch);
}

// Calls f(topic) with the Topic<T> named `name` ("shoal/sensor" or
// "sensor"); false if there is none.
template <class F>
bool WithTopic(std::string_view name, F&& f) {
  return AnyTopic([&](const auto& t) {
    const std::string_view full = t.name;
    if (name != full && name != full.substr(full.find('/') + 1)) return false;
    f(t);
    return true;
  });
}

const std::vector<std::string>& AllTopics() {
  static const std::vector<std::string> all = [] {
    std::vector<std::string> names;
    AnyTopic([&](const auto& t) {
      names.emplace_back(t.name);
      return false;
    });
    return names;
  }();
  return all;
}

std::string FullName(const std::string& name, const std::string& flag) {
  std::string full;
  if (!WithTopic(name, [&](const auto& t) { full = t.name; }))
    throw std::invalid_argument(flag + " " + name + ": expected one of sensor, action, pose, leader_command, "
                                "world_clock, formation, controller, robot_status, memory, learn_request, "
                                "learn_status, farm_worker, robot_claim (or all)");
  return full;
}

}  // namespace

std::vector<std::string> ResolveTopics(const std::vector<std::string>& names, const std::string& flag) {
  std::vector<std::string> out;
  for (const auto& n : names) {
    if (n == "all") {
      for (const auto& t : AllTopics())
        if (std::find(out.begin(), out.end(), t) == out.end()) out.push_back(t);
      continue;
    }
    const std::string full = FullName(n, flag);
    if (std::find(out.begin(), out.end(), full) == out.end()) out.push_back(full);
  }
  return out;
}

namespace {

template <class T>
constexpr bool kHasRobot = requires(const T& t) { t.robot_id; };

// ---------------------------------------------------------------- record

struct RecordOpts {
  service::DdsOptions dds;
  std::vector<std::string> topics{"all"};
  std::string out;
  double seconds = 0;
  bool until_finished = false;
  bool force = false;
  std::string note;
};

// One topic's reader. Samples are taken on the middleware's thread as they
// arrive (a lockstep world can outrun a polling recorder, and best-effort
// readers keep only the last few per robot). The middleware's thread never
// waits for the main one: that thread takes while holding `mu` (Fast DDS
// holds a lock of its own through the callback, and a callback that waited
// for `mu` deadlocked the recorder once in eight runs); a callback that
// finds `mu` taken leaves `pending` for the main thread to take up.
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

int Record(const RecordOpts& o) {
  if (o.out.empty()) throw std::invalid_argument("shoal record: give -o FILE (or shoal record inspect FILE)");
  const std::vector<std::string> names = ResolveTopics(o.topics);
  std::vector<RecordedTopic> topics;
  for (const auto& n : names)
    WithTopic(n, [&](const auto& t) { topics.push_back({t.name, msg::TypeOf<typename std::decay_t<decltype(t)>::Type>::id}); });
  service::StopOnSignal stop_signal;
  auto dds = service::MakeParticipant(o.dds, "shoal-record", "observer");
  proto::RecordingHeader header = record::MakeHeader(topics);
  header.set_recorder("shoal record");
  header.set_domain(o.dds.domain);
  header.set_dds(transport::BackendName(dds->backend()));
  header.set_note(o.note);
  record::RecordingWriter writer(o.out, header, o.force);

  std::mutex queue_mu;
  std::vector<record::Sample> queue;
  std::atomic<bool> finished{false};
  const int64_t start = service::MonotonicNs();
  std::vector<std::unique_ptr<Tap>> taps;
  // The readers alone own themselves (a drain points at its reader), and go
  // before their taps; before them, whatever way this function leaves, every
  // drain is cleared under its lock, so no callback reaches a reader that is
  // going.
  std::vector<std::shared_ptr<void>> readers;
  struct Unhook {
    std::vector<std::unique_ptr<Tap>>& taps;
    ~Unhook() {
      for (auto& tap : taps) {
        std::lock_guard lock(tap->mu);
        tap->drain = nullptr;
      }
    }
  } unhook{taps};
  for (uint32_t i = 0; i < topics.size(); ++i) {
    taps.push_back(std::make_unique<Tap>());
    Tap* raw = taps.back().get();
    WithTopic(topics[i].name, [&](const auto& t) {
      using T = typename std::decay_t<decltype(t)>::Type;
      auto signal = std::make_shared<transport::Signal>([raw] { raw->FromMiddleware(); });
      auto reader = std::make_shared<transport::Reader<T>>(dds->CreateReader(t, signal));
      readers.push_back(reader);
      std::lock_guard lock(raw->mu);
      raw->drain = [reader = reader.get(), i, start, &queue_mu, &queue, &finished] {
        reader->ForEach([&](const T& s) {
          record::Sample rs{i, service::MonotonicNs() - start, record::Encode(s)};
          if constexpr (std::is_same_v<T, msg::WorldClock>)
            if (s.state == msg::WorldState::kFinished) finished = true;
          std::lock_guard q(queue_mu);
          queue.push_back(std::move(rs));
        });
      };
    });
  }
  // Samples that came before a tap had its drain (transient local ones).
  for (auto& tap : taps) tap->FromMain();
  std::cerr << "recording " << names.size() << " topic(s) on domain " << o.dds.domain << " to " << o.out
            << (o.until_finished ? ", until the world finishes" : "")
            << (o.seconds > 0 ? ", for at most " + TextNumber(o.seconds) + " s" : "") << "\n";
  std::vector<record::Sample> batch;
  int64_t last_flush = start, finished_at = 0;
  const auto write_batch = [&] {
    {
      std::lock_guard q(queue_mu);
      batch.swap(queue);
    }
    for (const auto& s : batch) writer.Add(s.topic, s.time_ns, s.payload);
    batch.clear();
  };
  while (!stop_signal.token().stop_requested()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const int64_t now = service::MonotonicNs();
    write_batch();
    if (now - last_flush > 500'000'000) {
      for (auto& tap : taps)
        if (tap->pending) tap->FromMain();
      writer.Flush();
      last_flush = now;
    }
    if (o.seconds > 0 && static_cast<double>(now - start) * 1e-9 >= o.seconds) break;
    // The last tick's actions and statuses come after the world says it finished.
    if (o.until_finished && finished && finished_at == 0) finished_at = now;
    if (finished_at > 0 && now - finished_at > 1'000'000'000) break;
  }
  for (auto& tap : taps) {
    tap->FromMain();
    std::lock_guard lock(tap->mu);
    tap->drain = nullptr;
  }
  write_batch();
  writer.Close();
  struct rusage ru {};
  getrusage(RUSAGE_SELF, &ru);
  const double cpu = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
                     static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) * 1e-6;
  char secs[64];
  std::snprintf(secs, sizeof secs, "%.2f s (%.2f s of CPU)", static_cast<double>(service::MonotonicNs() - start) * 1e-9,
                cpu);
  std::cerr << "recorded " << writer.samples() << " samples (" << writer.bytes() << " bytes) in " << secs << " to "
            << o.out << "\n";
  return 0;
}

// ---------------------------------------------------------------- inspect

struct InspectOpts {
  std::string file;
  std::vector<std::string> topics;  // --samples: only these
  uint64_t samples = 0;             // print this many samples, as text
};

int Inspect(const InspectOpts& o) {
  const std::string& path = o.file;
  if (o.samples > 0) {
    std::set<std::string> only;
    for (const auto& n : ResolveTopics(o.topics)) only.insert(n);
    record::RecordingReader reader(path);
    record::Sample s;
    uint64_t shown = 0;
    while (shown < o.samples && reader.Next(&s)) {
      const auto& t = reader.topics()[s.topic];
      if (!only.empty() && !only.count(t.name)) continue;
      std::unique_ptr<google::protobuf::Message> m(
          google::protobuf::MessageFactory::generated_factory()->GetPrototype(record::DescriptorOf(t.type))->New());
      const bool ok = m->ParseFromString(s.payload);
      char at[32];
      std::snprintf(at, sizeof at, "%.6f", static_cast<double>(s.time_ns) * 1e-9);
      std::cout << at << " " << t.name << " " << (ok ? m->ShortDebugString() : "(does not decode)") << "\n";
      ++shown;
    }
    if (reader.cut()) {
      std::cerr << "shoal: " << *reader.cut() << "\n";
      return 2;
    }
    return 0;
  }
  record::RecordingReader reader(path);
  const record::Summary s = record::Summarize(reader);
  std::cout << path << ": " << record::FormatSummary(s);
  if (s.cut) {
    std::cerr << "shoal: " << *s.cut << "\n";
    return 2;
  }
  return 0;
}

// ---------------------------------------------------------------- replay

struct ReplayOpts {
  service::DdsOptions dds;
  std::string file;
  std::vector<std::string> topics;  // empty: the robots' inputs that were recorded
  std::string robots;               // empty: every robot
  double rate = 1;
  bool step = false;
  bool check = false;
  std::string source = "hardware";
  double match_wait_s = 10;
  int readers = 1;  // of shoal/sensor, before playing: a recorder beside the robots is one more
  double answer_wait_s = 0.2;
  int resends = 25;
};

// (robot, tick)
using TickKey = std::pair<uint32_t, uint64_t>;

struct Publisher {
  msg::TypeId type;
  std::function<bool(const std::string& payload)> write;
  std::function<int()> matched;
};

std::string Fields(const msg::ActionCommand& a) {
  shoal::samples::ActionCommand m;
  m.ParseFromString(record::Encode(a));
  return m.ShortDebugString();
}

int Replay(const ReplayOpts& o) {
  if (!(o.rate == 0 || (o.rate >= 0.001 && o.rate <= 1000)))
    throw std::invalid_argument("--rate " + TextNumber(o.rate) + ": expected 0 (as fast as it goes) or 0.001..1000");
  if (o.source != "hardware" && o.source != "recorded")
    throw std::invalid_argument("--source " + o.source + ": expected hardware or recorded");
  record::RecordingReader reader(o.file);
  std::set<std::string> recorded;
  for (const auto& t : reader.topics()) recorded.insert(t.name);
  std::vector<std::string> names;
  if (o.topics.empty()) {
    // A secure replay's identity may publish readings and the clock only;
    // the formation and the controller then come from the console and the farm.
    const std::vector<std::string> inputs =
        o.dds.security.empty()  // $SHOAL_SECURITY fills it too
            ? std::vector<std::string>{"shoal/sensor", "shoal/world_clock", "shoal/formation", "shoal/controller"}
            : std::vector<std::string>{"shoal/sensor", "shoal/world_clock"};
    for (const auto& n : inputs)
      if (recorded.count(n)) names.push_back(n);
    if (names.empty()) throw std::invalid_argument(o.file + ": records none of the robots' inputs (sensor, world_clock, formation, controller); give --topics");
  } else {
    names = ResolveTopics(o.topics);
    for (const auto& n : names)
      if (!recorded.count(n)) throw std::invalid_argument("--topics " + n + ": " + o.file + " has no samples of it");
  }
  const bool replays_sensor = std::find(names.begin(), names.end(), "shoal/sensor") != names.end();
  // The replay reads the robots' actions and statuses: played back too, it
  // would hear its own and compare the recording with itself.
  for (const char* own : {"shoal/action", "shoal/robot_status"})
    if ((o.step || o.check) && std::find(names.begin(), names.end(), own) != names.end())
      throw std::invalid_argument(std::string("--topics ") + own + ": --step and --check listen to the robots on it; "
                                  "leave it out of what is played");
  if (o.step && !replays_sensor) throw std::invalid_argument("--step: paces by the sensor topic, which is not replayed");
  std::set<uint32_t> only;
  if (!o.robots.empty())
    for (uint32_t id : service::ParseIds(o.robots)) only.insert(id);
  const auto wanted = [&](uint32_t robot) { return only.empty() || only.count(robot) > 0; };

  // The recorded answers, for --check.
  std::map<TickKey, std::string> expected;
  if (o.check) {
    record::RecordingReader pass(o.file);
    int action_topic = -1;
    for (size_t i = 0; i < pass.topics().size(); ++i)
      if (pass.topics()[i].name == "shoal/action") action_topic = static_cast<int>(i);
    if (action_topic < 0) throw std::invalid_argument("--check: " + o.file + " has no shoal/action samples to compare with");
    record::Sample s;
    while (pass.Next(&s))
      if (static_cast<int>(s.topic) == action_topic) {
        try {
          const auto a = record::Decode<msg::ActionCommand>(s.payload);
          if (wanted(a.robot_id)) expected.emplace(TickKey{a.robot_id, a.tick}, s.payload);
        } catch (const std::runtime_error&) {
          // counted when the replay itself meets it
        }
      }
  }

  service::StopOnSignal stop_signal;
  auto dds = service::MakeParticipant(o.dds, "shoal-replay", "replay");
  const bool hardware = o.source == "hardware";
  std::map<std::string, Publisher> pubs;
  for (const auto& n : names)
    WithTopic(n, [&](const auto& t) {
      using T = typename std::decay_t<decltype(t)>::Type;
      auto w = std::make_shared<transport::Writer<T>>(dds->CreateWriter(t));
      Publisher p;
      p.type = msg::TypeOf<T>::id;
      p.write = [w, hardware, &wanted](const std::string& payload) {
        T s = record::Decode<T>(payload);
        if constexpr (kHasRobot<T>)
          if (!wanted(s.robot_id)) return false;
        if constexpr (std::is_same_v<T, msg::SensorReading>)
          if (hardware) s.source = msg::SensorSource::kHardware;
        return w->Write(s);
      };
      p.matched = [w] { return w->matched(); };
      pubs.emplace(n, std::move(p));
    });
  auto status_r = dds->CreateReader(transport::topics::kRobotStatus);
  auto action_signal = std::make_shared<transport::Signal>();
  auto action_r = dds->CreateReader(transport::topics::kAction, action_signal);
  std::map<TickKey, msg::ActionCommand> answers;
  std::set<uint32_t> ready;
  const auto poll = [&] {
    status_r.ForEach([&](const msg::RobotStatus& s) {
      if (s.has_assignment && s.controller != "none") ready.insert(s.robot_id);
    });
    action_r.ForEach([&](const msg::ActionCommand& a) {
      if (wanted(a.robot_id)) answers.emplace(TickKey{a.robot_id, a.tick}, a);
    });
  };
  const auto stop = stop_signal.token();
  const auto wait_until = [&](double seconds, const std::function<bool()>& done) {
    const int64_t end = service::MonotonicNs() + static_cast<int64_t>(seconds * 1e9);
    while (!done() && !stop.stop_requested() && service::MonotonicNs() < end) {
      action_signal->WaitFor(std::chrono::milliseconds(2));
      poll();
    }
    return done();
  };
  if (replays_sensor) {
    const bool matched =
        wait_until(o.match_wait_s, [&] { return pubs.at("shoal/sensor").matched() >= o.readers; });
    if (!matched && o.step)
      throw std::runtime_error("--step: " + std::to_string(pubs.at("shoal/sensor").matched()) + " of the " +
                               std::to_string(o.readers) + " reader(s) of shoal/sensor asked for matched in " +
                               TextNumber(o.match_wait_s) + " s");
    if (!matched)
      std::cerr << pubs.at("shoal/sensor").matched() << " of the " << o.readers
                << " reader(s) of shoal/sensor asked for matched in " << TextNumber(o.match_wait_s)
                << " s; playing anyway\n";
  }

  uint64_t played = 0, readings = 0, resent = 0, unanswered = 0, ungated = 0;
  std::set<uint32_t> gated;
  // --step waits only for robots that answer: one that never reported ready,
  // or left three readings in a row unanswered, plays on without waiting
  // (else each of its readings would cost the whole re-send budget).
  std::set<uint32_t> deaf;
  std::map<uint32_t, int> missed_in_a_row;
  const int64_t t_start = service::MonotonicNs();
  int64_t base = t_start, first_time = -1;  // wall time that recorded time `first_time` maps to
  int64_t last_time = 0, waited = 0;
  uint64_t undecodable = 0;
  std::string first_bad;
  record::Sample s;
  while (!stop.stop_requested() && reader.Next(&s)) {
    const std::string& topic = reader.topics()[s.topic].name;
    auto it = pubs.find(topic);
    if (it == pubs.end()) continue;
    if (first_time < 0) first_time = s.time_ns;
    last_time = s.time_ns;
    try {
      std::optional<msg::SensorReading> reading;
      if (it->second.type == msg::TypeId::kSensorReading) {
        reading = record::Decode<msg::SensorReading>(s.payload);
        if (!wanted(reading->robot_id)) continue;
        // As a world does: the first reading waits for the robot to have an
        // assignment and a controller (what it would have had live).
        if (!gated.count(reading->robot_id)) {
          gated.insert(reading->robot_id);
          const int64_t before = service::MonotonicNs();
          if (!wait_until(o.match_wait_s, [&] { return ready.count(reading->robot_id) > 0; })) {
            ++ungated;
            deaf.insert(reading->robot_id);
            std::cerr << "robot " << reading->robot_id << " has no assignment and controller after "
                      << TextNumber(o.match_wait_s) << " s; playing anyway" << (o.step ? ", without waiting for it" : "")
                      << "\n";
          }
          waited += service::MonotonicNs() - before;
          base += service::MonotonicNs() - before;
        }
      }
      if (o.rate > 0 && !o.step) {
        const int64_t due = base + static_cast<int64_t>(static_cast<double>(s.time_ns - first_time) / o.rate);
        while (!stop.stop_requested() && service::MonotonicNs() < due) {
          const int64_t left = due - service::MonotonicNs();
          std::this_thread::sleep_for(std::chrono::nanoseconds(std::min<int64_t>(left, 5'000'000)));
          poll();
        }
      }
      if (it->second.write(s.payload)) ++played;
      if (reading) {
        ++readings;
        if (o.step && !deaf.count(reading->robot_id)) {
          const TickKey key{reading->robot_id, reading->tick};
          int tries = 0;
          bool answered = true;
          while (!wait_until(o.answer_wait_s, [&] { return answers.count(key) > 0; }) && !stop.stop_requested()) {
            if (++tries > o.resends) {
              answered = false;
              break;
            }
            ++resent;  // best effort: the reading or its answer was lost
            it->second.write(s.payload);
          }
          if (answered) {
            missed_in_a_row[reading->robot_id] = 0;
          } else {
            ++unanswered;
            if (++missed_in_a_row[reading->robot_id] == 3) {
              deaf.insert(reading->robot_id);
              std::cerr << "robot " << reading->robot_id << " left 3 readings in a row unanswered (tick " << reading->tick
                        << "); playing on without waiting for it\n";
            }
          }
        } else if (o.step) {
          ++unanswered;
        }
      }
    } catch (const std::runtime_error& e) {
      // A sample this shoal cannot decode: skipped, counted, named once.
      if (undecodable++ == 0)
        first_bad = "sample " + std::to_string(reader.samples_read()) + " (" + topic + "): " + e.what();
    }
    poll();
  }
  const int64_t t_end = service::MonotonicNs();
  // Answers to the last readings are still on their way, and the last
  // samples (the clock saying the world finished) still in the middleware:
  // a participant that goes at once can take them with it. Not counted in
  // the time played.
  wait_until(!o.step && o.check ? 1.0 : 0.5, [] { return false; });
  poll();
  char secs[160];
  std::snprintf(secs, sizeof secs, "%.2f s (%.2f s of it waiting for robots to be ready; %.2f s of recording)",
                static_cast<double>(t_end - t_start) * 1e-9, static_cast<double>(waited) * 1e-9,
                first_time < 0 ? 0.0 : static_cast<double>(last_time - first_time) * 1e-9);
  std::cout << "replayed " << played << " samples of " << names.size() << " topic(s) from " << o.file << " in "
            << secs;
  if (o.step) std::cout << "; " << readings << " readings, " << resent << " re-sent, " << unanswered << " unanswered";
  if (ungated > 0) std::cout << "; " << ungated << " robot(s) never reported ready";
  std::cout << "\n";
  int rc = 0;
  if (o.check) {
    uint64_t same = 0, differ = 0, missing = 0, extra = 0;
    for (const auto& [key, want] : expected) {
      auto a = answers.find(key);
      if (a == answers.end()) {
        ++missing;
        continue;
      }
      // When the robot took the reading and answered is its clock's, not its decision.
      const auto untimed = [](msg::ActionCommand c) {
        c.received_ns = c.answered_ns = 0;
        return record::Encode(c);
      };
      if (untimed(a->second) == untimed(record::Decode<msg::ActionCommand>(want))) {
        ++same;
      } else if (++differ <= 5) {
        std::cout << "robot " << key.first << " tick " << key.second << ":\n  recorded " <<
            Fields(record::Decode<msg::ActionCommand>(want)) << "\n  replayed " << Fields(a->second) << "\n";
      }
    }
    for (const auto& [key, a] : answers)
      if (!expected.count(key)) ++extra;
    std::cout << "check: " << expected.size() << " recorded actions; " << same << " identical bit for bit, " << differ
              << " differ, " << missing << " not answered; " << extra << " answers with no recorded action\n";
    if (differ > 0 || missing > 0 || same == 0) rc = 1;
  }
  // A failed check says most (exit 1); then a cut or undecodable samples (2).
  if (undecodable > 0) {
    std::cerr << "shoal: " << o.file << ": " << undecodable << " sample(s) skipped that do not decode, the first "
              << first_bad << "\n";
    if (rc == 0) rc = 2;
  }
  if (reader.cut()) {
    std::cerr << "shoal: " << *reader.cut() << "; the " << reader.samples_read() << " samples before it were read\n";
    if (rc == 0) rc = 2;
  }
  return rc;
}

}  // namespace

void AddRecord(CLI::App& app, RunFn* run) {
  auto* rec = app.add_subcommand("record", "Record a session's samples to a file (shoal replay plays it back)");
  auto ro = std::make_shared<RecordOpts>();
  rec->add_option("-o,--output", ro->out, "The recording (written as FILE.part, renamed when done)");
  rec->add_option("--topics", ro->topics, "Topics to record: sensor, action, ... or all")
      ->capture_default_str()
      ->delimiter(',');
  rec->add_option("--seconds", ro->seconds, "Stop after this long (0: when stopped)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 7.0 * 86400));
  rec->add_flag("--until-finished", ro->until_finished, "Stop a second after the world says it finished");
  rec->add_flag("--force", ro->force, "Replace an existing recording");
  rec->add_option("--note", ro->note, "Free text kept in the header");
  service::AddDdsOptions(*rec, &ro->dds);
  auto* inspect = rec->add_subcommand("inspect", "Summarise a recording: topics, samples, rates, robots, lost ticks");
  auto io = std::make_shared<InspectOpts>();
  inspect->add_option("file", io->file, "The recording")->required();
  inspect->add_option("--samples", io->samples, "Print the first N samples as text instead");
  inspect->add_option("--topics", io->topics, "--samples: of these topics only")->delimiter(',');
  inspect->callback([io, run] { *run = [io] { return Inspect(*io); }; });
  rec->callback([rec, ro, run] {
    if (rec->get_subcommands().empty()) *run = [ro] { return Record(*ro); };
  });

  auto* rep = app.add_subcommand("replay", "Play a recording back onto the domain (readings as a hardware source)");
  auto po = std::make_shared<ReplayOpts>();
  rep->add_option("file", po->file, "The recording (shoal record)")->required();
  rep->add_option("--topics", po->topics,
                  "Topics to play (default: the robots' inputs that were recorded: sensor, world_clock, formation, "
                  "controller; with --security sensor and world_clock)")
      ->delimiter(',');
  rep->add_option("--robots", po->robots, "Play only these robots' samples, \"1-3,5\"");
  rep->add_option("--rate", po->rate, "Pace: 1 as recorded, 2 twice as fast, 0 as fast as it goes")->capture_default_str();
  rep->add_flag("--step", po->step,
                "Lockstep: each reading waits for its robot's action (re-sent if lost), as a lockstep world does");
  rep->add_flag("--check", po->check, "Compare the robots' actions with the recorded ones, bit for bit (exit 1 if any differ)");
  rep->add_option("--source", po->source, "Readings go out as hardware (default) or as recorded")->capture_default_str();
  rep->add_option("--match-wait", po->match_wait_s, "Wait this long for a robot to match and be ready")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 600.0));
  rep->add_option("--readers", po->readers,
                  "Wait (up to --match-wait) for this many readers of shoal/sensor before playing: the robots' "
                  "processes, and a recorder beside them")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  rep->add_option("--answer-wait", po->answer_wait_s, "--step: re-send a reading unanswered after this many s")
      ->capture_default_str()
      ->check(CLI::Range(0.001, 60.0));
  service::AddDdsOptions(*rep, &po->dds);
  rep->callback([po, run] { *run = [po] { return Replay(*po); }; });
}

}  // namespace shoal::cli
