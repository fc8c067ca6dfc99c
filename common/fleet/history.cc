#include "common/fleet/history.h"

#include <time.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>
#include <tuple>


namespace shoal::fleet {

namespace {
// ISO 8601 to the millisecond: a restarted process's events sort after its
// predecessor's (as text) unless both fall in one millisecond.
std::string UtcMs() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  tm t{};
  gmtime_r(&ts.tv_sec, &t);
  char buf[40];
  const size_t n = std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &t);
  std::snprintf(buf + n, sizeof buf - n, ".%03ldZ", ts.tv_nsec / 1'000'000);
  return buf;
}
}  // namespace

std::string ExpandHistoryPath(std::string path) {
  char host[256] = "host";
  gethostname(host, sizeof host - 1);
  for (size_t at; (at = path.find("{host}")) != std::string::npos;) path.replace(at, 6, host);
  return path;
}

HistoryLog::HistoryLog(const std::string& path_pattern, std::string who, std::string instance)
    : who_(std::move(who)), instance_(std::move(instance)) {
  if (path_pattern.empty()) return;
  const std::string path = ExpandHistoryPath(path_pattern);
  std::error_code ec;  // a missing folder is made; a failure shows as the open's
  if (const auto dir = std::filesystem::path(path).parent_path(); !dir.empty()) std::filesystem::create_directories(dir, ec);
  file_ = std::fopen(path.c_str(), "a+");
  if (file_ == nullptr) throw std::runtime_error("history file " + path + ": cannot open for appending");
  // A predecessor killed mid-line left it without a newline: end that line
  // first, so the torn event stays one bad line and is not glued to ours.
  if (std::fseek(file_, -1, SEEK_END) == 0 && std::fgetc(file_) != '\n') {
    std::fputc('\n', file_);
    std::fflush(file_);
  }
}

HistoryLog::~HistoryLog() {
  if (file_ != nullptr) std::fclose(file_);
}

void HistoryLog::Record(HistoryEvent e) {
  if (file_ == nullptr) return;
  nlohmann::json j = {{"event", e.event},
                      {"who", e.who.empty() ? who_ : e.who},
                      {"instance", e.instance.empty() ? instance_ : e.instance},
                      {"utc", UtcMs()}};
  if (e.robot) j["robot"] = e.robot;
  if (e.version) j["version"] = e.version;
  if (e.request) j["request"] = e.request;
  if (!e.worker.empty()) j["worker"] = e.worker;
  if (!e.detail.empty()) j["detail"] = e.detail;
  const std::string line = j.dump() + "\n";
  std::lock_guard lock(mu_);
  std::fputs(line.c_str(), file_);
  std::fflush(file_);
}

std::vector<HistoryEvent> ReadHistory(const std::string& path, int* torn) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("history file " + path + ": cannot open");
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  // A kill can cut only the last line, and then it has no newline.
  in.clear();
  in.seekg(0, std::ios::end);
  const bool ends_in_newline = [&] {
    if (in.tellg() <= 0) return true;
    in.seekg(-1, std::ios::end);
    return in.get() == '\n';
  }();
  std::vector<HistoryEvent> out;
  if (torn) *torn = 0;
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string where = path + ":" + std::to_string(i + 1);
    if (lines[i].empty()) continue;
    nlohmann::json j = nlohmann::json::parse(lines[i], nullptr, false);
    if (j.is_discarded()) {
      // A kill cuts the last line; a restart that appended after it ended
      // that line first, so a cut event is also a line whose next one
      // starts a process.
      const bool last = i + 1 == lines.size() && !ends_in_newline;
      const bool before_restart = i + 1 < lines.size() && lines[i + 1].find("\"event\":\"start\"") != std::string::npos;
      if (last || before_restart) {
        if (torn) ++*torn;
        continue;
      }
      throw std::invalid_argument(where + ": not a JSON object");
    }
    if (!j.is_object() || !j.contains("event") || !j["event"].is_string())
      throw std::invalid_argument(where + ": expected an object with a string \"event\"");
    HistoryEvent e;
    e.where = where;
    const auto text = [&](const char* k, std::string* v) {
      if (!j.contains(k)) return;
      if (!j[k].is_string()) throw std::invalid_argument(where + ": \"" + k + "\" must be a string");
      *v = j[k].get<std::string>();
    };
    const auto number = [&](const char* k, auto* v) {
      if (!j.contains(k)) return;
      if (!j[k].is_number_unsigned()) throw std::invalid_argument(where + ": \"" + k + "\" must be a non-negative integer");
      *v = j[k].get<std::remove_pointer_t<decltype(v)>>();
    };
    text("event", &e.event);
    text("who", &e.who);
    text("instance", &e.instance);
    text("utc", &e.utc);
    text("worker", &e.worker);
    text("detail", &e.detail);
    number("robot", &e.robot);
    number("version", &e.version);
    number("request", &e.request);
    out.push_back(std::move(e));
  }
  return out;
}

HistoryVerdict CheckHistory(const std::vector<HistoryEvent>& events, bool open_ok) {
  HistoryVerdict v;
  v.events = events.size();
  std::set<std::pair<uint32_t, uint64_t>> sent;
  std::map<uint64_t, std::pair<uint64_t, std::string>> version_of_request;  // request -> (version, where)
  std::set<uint64_t> spooled;
  std::set<uint32_t> robots;
  std::set<uint64_t> requests;
  for (const HistoryEvent& e : events) {
    if (e.event == "start" && !e.who.empty()) {
      // counted below, per who
    } else if (e.event == "sent") {
      sent.insert({e.robot, e.version});
      if (e.request) {
        auto [it, fresh] = version_of_request.try_emplace(e.request, e.version, e.where);
        if (!fresh && it->second.first != e.version)
          v.violations.push_back(e.where + ": request " + std::to_string(e.request) + " got v" + std::to_string(e.version) +
                                 " and also v" + std::to_string(it->second.first) + " (" + it->second.second +
                                 "): one request, two controllers");
      }
    } else if (e.event == "spooled") {
      spooled.insert(e.request);
    }
  }
  std::map<std::string, int> starts;
  for (const HistoryEvent& e : events) {
    if (e.event == "start") ++starts[e.who];
    if (e.event == "gone") ++v.gone;
    if (e.event == "reading_refused") ++v.refused_readings;
  }
  for (const auto& [who, n] : starts) v.restarts += static_cast<size_t>(n - 1);

  // Per robot, its processes in the order they started (utc is ISO 8601: sorts as text).
  struct Run {
    std::string first_utc;
    uint64_t first = 0, last = 0;
    std::string last_where;
    std::map<uint64_t, int> applied_per_request;
  };
  std::map<uint32_t, std::map<std::string, Run>> runs;  // robot -> instance -> run
  std::map<std::pair<uint32_t, uint64_t>, std::vector<std::string>> ends;  // (robot, request) -> where
  std::map<std::pair<uint32_t, uint64_t>, std::string> acked;
  for (const HistoryEvent& e : events) {
    if (e.event == "applied") {
      ++v.applied;
      robots.insert(e.robot);
      if (!sent.count({e.robot, e.version}))
        v.violations.push_back(e.where + ": robot " + std::to_string(e.robot) + " applied v" + std::to_string(e.version) +
                               ", which no one sent it");
      Run& r = runs[e.robot][e.instance];
      if (r.first_utc.empty() || e.utc < r.first_utc) r.first_utc = e.utc;
      if (r.last && e.version <= r.last)
        v.violations.push_back(e.where + ": robot " + std::to_string(e.robot) + " applied v" + std::to_string(e.version) +
                               " after v" + std::to_string(r.last) + " (" + r.last_where + "): versions must increase");
      if (!r.first) r.first = e.version;
      r.last = std::max(r.last, e.version);
      r.last_where = e.where;
      if (e.request && ++r.applied_per_request[e.request] == 2)
        v.violations.push_back(e.where + ": robot " + std::to_string(e.robot) + " applied a second controller for request " +
                               std::to_string(e.request));
    } else if (e.event == "acked") {
      requests.insert(e.request);
      acked.try_emplace({e.robot, e.request}, e.where);
      if (!spooled.count(e.request))
        v.violations.push_back(e.where + ": request " + std::to_string(e.request) + " was acknowledged (by " + e.worker +
                               ") but no worker recorded spooling it");
    } else if (e.event == "ended") {
      ends[{e.robot, e.request}].push_back(e.where);
    }
  }
  for (const auto& [robot, by_instance] : runs) {
    std::vector<const Run*> order;
    for (const auto& [instance, r] : by_instance) order.push_back(&r);
    std::sort(order.begin(), order.end(), [](const Run* a, const Run* b) { return a->first_utc < b->first_utc; });
    const Run* highest = nullptr;  // of every earlier process of this robot
    for (const Run* run : order) {
      if (highest && run->first < highest->last)
        v.violations.push_back(run->last_where + ": robot " + std::to_string(robot) + " restarted at v" +
                               std::to_string(run->first) + ", below the v" + std::to_string(highest->last) +
                               " it ran before (" + highest->last_where + ")");
      if (!highest || run->last > highest->last) highest = run;
    }
  }
  for (const auto& [key, where] : acked) {
    const auto it = ends.find(key);
    const size_t n = it == ends.end() ? 0 : it->second.size();
    if (n == 0 && !open_ok)
      v.violations.push_back(where + ": robot " + std::to_string(key.first) + "'s request " + std::to_string(key.second) +
                             " was acknowledged and never ended");
    if (n > 1)
      v.violations.push_back(it->second[1] + ": robot " + std::to_string(key.first) + "'s request " +
                             std::to_string(key.second) + " ended " + std::to_string(n) + " times");
  }
  v.robots = robots.size();
  v.requests = requests.size();
  return v;
}

}  // namespace shoal::fleet
