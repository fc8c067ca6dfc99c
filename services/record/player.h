// shoal replay's participant: a recording played back onto the domain, so
// that an unchanged shoal-robot runs on a recorded session as it would on
// microphones. Paced as recorded (or faster), or in lockstep: each reading
// waits for its robot's action, as a lockstep world does. With a check, the
// robots' actions are compared with the recorded ones, bit for bit.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <stop_token>
#include <string>
#include <utility>
#include <vector>

#include "common/transport/transport.h"

namespace shoal::record {

// What is played when the user names no topics: the robots' inputs that
// were recorded. A secure replay's identity may publish readings and the
// clock only; the formation and the controller then come from the console
// and the farm. Throws std::invalid_argument when `requested` (full names)
// names a topic `recorded` lacks, or one the replay listens to itself
// (`listens`: --step or --check hear the robots' actions and statuses),
// or when --step has no readings to pace by; `file` names the recording.
std::vector<std::string> ChooseTopics(const std::set<std::string>& recorded, const std::vector<std::string>& requested,
                                      bool secure, bool listens, bool step, const std::string& file);

struct PlayerOptions {
  std::string file;
  std::vector<std::string> topics;  // what ChooseTopics gives (short names too; an unknown one is refused)
  std::set<uint32_t> robots;        // play only these robots' samples; empty: every robot
  double rate = 1;                  // 1 as recorded, 2 twice as fast, 0 as fast as it goes
  bool step = false;                // lockstep, re-sending a reading unanswered after answer_wait_s
  bool check = false;
  bool hardware = true;             // readings go out marked as from microphones
  double match_wait_s = 10;         // for the readers of shoal/sensor, and for each robot to be ready
  int readers = 1;                  // of shoal/sensor, before playing: a recorder beside the robots is one more
  double answer_wait_s = 0.2;
  int resends = 25;
  // Progress lines: robots that never became ready or stopped answering.
  std::function<void(const std::string&)> say = [](const std::string&) {};
  // Throws std::invalid_argument naming the flag: --rate, --readers.
  void Validate() const;
};

// The robots' answers against the recorded actions, (robot, tick) by (robot, tick).
struct CheckResult {
  uint64_t recorded = 0, same = 0, differ = 0, missing = 0, extra = 0;
  // The first differences, recorded then replayed, as text.
  std::vector<std::string> differences;
  bool passed() const { return differ == 0 && missing == 0 && same > 0; }
};

struct ReplayResult {
  uint64_t played = 0, readings = 0, resent = 0, unanswered = 0;
  uint64_t ungated = 0;  // robots that never reported ready
  double seconds = 0, waited_s = 0, recording_s = 0;
  uint64_t undecodable = 0;  // samples skipped; the first is named in first_bad
  std::string first_bad;
  std::optional<std::string> cut;  // the recording ends mid-sample: where
  uint64_t samples_read = 0;
  std::optional<CheckResult> check;
};

using TickKey = std::pair<uint32_t, uint64_t>;  // (robot, tick)

// The recorded actions of the wanted robots (all if `robots` is empty), by
// (robot, tick), encoded. Throws std::invalid_argument when `file` has no
// shoal/action topic; an action that does not decode is left out (the
// replay counts it when it meets it).
std::map<TickKey, std::string> RecordedActions(const std::string& file, const std::set<uint32_t>& robots);

// Compares bit for bit, setting aside the robots' clock stamps (when a
// robot took the reading and answered is its clock's, not its decision).
CheckResult CompareActions(const std::map<TickKey, std::string>& recorded,
                           const std::map<TickKey, msg::ActionCommand>& answers, size_t shown = 5);

// Plays `o.file` until its end or `stop`. Throws std::invalid_argument or
// std::runtime_error on what stops it before it plays (an unreadable file,
// --step without readers); a cut or undecodable samples are reported in
// the result, and what came before them is played.
ReplayResult Replay(const PlayerOptions& o, transport::Participant& dds, std::stop_token stop);

}  // namespace shoal::record
