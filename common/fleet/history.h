// A fleet's history: what each participant did, one JSON object per line in a
// file of its own (`--event-log FILE` on the services), and the checker that
// reads the merged files and asserts the loop's invariants. The check is of
// what was recorded, not of a glance at the logs; a fault run (a killed
// worker, lost samples) passes only if no invariant broke.
//
// Events (field "event"), each with "who", "instance" and "utc":
//   start        a process began (restarts are counted from these)
//   sent         a controller was published: robot, version, request (0: none)
//   applied      a robot made a controller active: robot, version, request
//   refused      a robot refused a controller: robot, version, detail
//   uploaded     a robot asked the farm: robot, request
//   acked        a farm worker acknowledged a robot's request: robot, request, worker
//   spooled      a worker wrote a request and its memory to its spool: robot, request, worker
//   ended        a robot's acknowledged request is over (answered, failed or
//                given up; detail says why when it was dropped unanswered): robot, request
//   kept, rolled_back   a probation's outcome: robot, version
#pragma once

#include <cstdint>
#include <cstdio>
#include <mutex>
#include <string>
#include <vector>

namespace shoal::fleet {

struct HistoryEvent {
  std::string event{}, who{}, instance{}, utc{}, worker{}, detail{};
  uint32_t robot = 0;
  uint64_t version = 0, request = 0;
  std::string where{};  // file:line, for the checker's messages
};

// Appends events to a file, a line each, flushed as written: a process that
// is SIGKILLed loses at most the line it was writing. Not copyable; safe to
// call from several threads. An empty path records nothing.
class HistoryLog {
 public:
  HistoryLog() = default;
  // "{host}" in the path becomes the host name (a container's own: one file
  // per container, which a restarted container appends to). Throws
  // std::runtime_error naming the path when it cannot be opened.
  HistoryLog(const std::string& path, std::string who, std::string instance);
  ~HistoryLog();
  HistoryLog(const HistoryLog&) = delete;
  HistoryLog& operator=(const HistoryLog&) = delete;
  bool enabled() const { return file_ != nullptr; }
  // `e.who`/`e.instance` default to the log's own; `e.utc` is set here.
  void Record(HistoryEvent e);

 private:
  std::FILE* file_ = nullptr;
  std::string who_, instance_;
  std::mutex mu_;
};

// `path` with "{host}" replaced by this host's name.
std::string ExpandHistoryPath(std::string path);

// Reads one history file. A line that is not an event (bad JSON, no "event",
// a field of the wrong type) throws std::invalid_argument naming file:line;
// a line cut short by a kill (the last one, or one a restarted process's
// "start" follows) is skipped and counted in *torn.
std::vector<HistoryEvent> ReadHistory(const std::string& path, int* torn = nullptr);

struct HistoryVerdict {
  std::vector<std::string> violations;  // each names the event's file:line
  size_t events = 0, robots = 0, requests = 0, restarts = 0, applied = 0;
  size_t gone = 0, refused_readings = 0;  // told, not checked: the world's "gone", the robots' "reading_refused"
  bool ok() const { return violations.empty(); }
};

// The invariants, over the events of every file. Hosts' clocks differ, so
// 1 and 3 ask that the other event exists, not that it came first:
//  1. a robot applies only a version that was sent to it;
//  2. a robot's versions only increase: strictly within one process, and a
//     restarted robot starts at or above where it was;
//  3. every acknowledged request was spooled by a worker first (the
//     acknowledgement promises the memory is on disk);
//  4. one request yields one controller: every version sent for it is the
//     same, and a robot applies it at most once per process;
//  5. every acknowledged request ends exactly once for its robot, unless
//     `open_ok` (a run stopped on purpose mid-job).
HistoryVerdict CheckHistory(const std::vector<HistoryEvent>& events, bool open_ok = false);

}  // namespace shoal::fleet
