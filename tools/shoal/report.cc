#include "tools/shoal/report.h"

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>

#include "common/base/atomic_file.h"
#include "common/base/utc.h"

namespace shoal::cli {


void WriteJson(const std::string& path, const nlohmann::json& j) { WriteFileAtomic(path, j.dump(1) + "\n"); }

std::string DataFile(const std::string& relative) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path bin = fs::read_symlink("/proc/self/exe", ec).parent_path();
  // The build tree keeps share/ beside the binaries; an install puts it beside bin/.
  for (const fs::path& root : {bin / "share/shoal", bin.parent_path() / "share/shoal"})
    if (fs::exists(root / relative)) return (root / relative).string();
  throw std::runtime_error("shoal's data file " + relative + " is neither in " + (bin / "share/shoal").string() +
                           " nor in " + (bin.parent_path() / "share/shoal").string() + ": reinstall shoal");
}

static std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

bool Plot(const std::string& script, const std::string& json_path, const std::string& out_prefix) {
  // Debian's python3 sees Debian's matplotlib; a python3 earlier on PATH may not.
  const char* python = std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  std::string path;
  try {
    path = DataFile("plot/" + script);
  } catch (const std::runtime_error& e) {
    std::cerr << "shoal: warning: " << e.what() << "; no plot made\n";
    return false;
  }
  const std::string cmd = std::string(python) + " " + ShellQuote(path) + " " + ShellQuote(json_path) + " " +
                          ShellQuote(out_prefix) + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) {
    std::cerr << "shoal: warning: cannot run " << path << "; no plot made\n";
    return false;
  }
  std::string output;
  char buf[512];
  while (fgets(buf, sizeof buf, p)) output += buf;
  const int status = pclose(p);
  if (status != 0) {
    std::cerr << "shoal: warning: plotting failed (" << script << "); the JSON report is complete\n" << output;
    return false;
  }
  return true;
}

nlohmann::json Points(const std::vector<sim::Vec2>& v) {
  nlohmann::json x = nlohmann::json::array(), y = nlohmann::json::array();
  for (const auto& p : v) x.push_back(p.x), y.push_back(p.y);
  return {{"x", x}, {"y", y}};
}

nlohmann::json HistoryToJson(const std::vector<ga::GenerationStats>& h) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& s : h) a.push_back({{"generation", s.generation}, {"best", s.best}, {"mean", s.mean}, {"worst", s.worst}});
  return a;
}

nlohmann::json FormationToJson(const formation::FormationResult& r, bool series) {
  using nlohmann::json;
  json pairs = json::array();
  for (const auto& p : r.pairs)
    pairs.push_back({{"follower", p.follower}, {"leader", p.leader}, {"mean", p.mean}, {"sd", p.sd}, {"min", p.min},
                     {"max", p.max}, {"final", p.final}, {"lost_events", p.lost_events}});
  json j = {{"mean_distance", r.mean_distance},
            {"max_distance", r.max_distance},
            {"lost_leader_events", r.lost_leader_events},
            {"followers_ever_lost", r.followers_ever_lost},
            {"collisions", r.collisions},
            {"collisions_after_settle", r.collisions_settled},
            {"steps", r.steps},
            {"leader_finished", r.leader_finished},
            {"pairs", pairs}};
  json losses = json::array();
  for (const auto& e : r.losses) {
    // Never near since the start: nothing to trace it to.
    const bool traced = e.near_at_s >= 0;
    const auto or_null = [traced](const json& v) { return traced ? v : json(nullptr); };
    losses.push_back({{"follower", e.follower}, {"leader", e.leader}, {"lost_at_s", e.lost_at_s},
                      {"near_at_s", or_null(e.near_at_s)}, {"bearing_deg", or_null(e.bearing_deg)},
                      {"behind", or_null(e.behind)}, {"leader_turned_deg", or_null(e.leader_turned_deg)},
                      {"closest_m", or_null(e.closest_m)}});
  }
  j["losses"] = losses;
  j["near_samples"] = r.near_samples;
  j["near_samples_behind"] = r.near_samples_behind;
  if (std::isfinite(r.sibling_min_separation)) {
    j["sibling_min_separation"] = r.sibling_min_separation;
    j["sibling_contacts"] = r.sibling_contacts;
  }
  if (series) {
    j["time"] = r.time;
    json d = json::array();
    for (const auto& s : r.distance) d.push_back(s);
    j["distance"] = d;
    json t = json::array();
    for (const auto& traj : r.trajectory) {
      json xs = json::array(), ys = json::array();
      for (const auto& v : traj) {
        xs.push_back(std::round(v.x * 1000) / 1000);
        ys.push_back(std::round(v.y * 1000) / 1000);
      }
      t.push_back({{"x", xs}, {"y", ys}});
    }
    j["trajectory"] = t;
  }
  return j;
}

void PrintTable(const std::vector<std::vector<std::string>>& rows) {
  std::vector<size_t> width;
  for (const auto& r : rows)
    for (size_t c = 0; c < r.size(); ++c) {
      if (width.size() <= c) width.push_back(0);
      width[c] = std::max(width[c], r[c].size());
    }
  for (const auto& r : rows) {
    std::string line;
    for (size_t c = 0; c < r.size(); ++c) {
      std::string cell = r[c];
      cell.resize(width[c], ' ');
      line += (c ? "  " : "") + cell;
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    std::cout << line << "\n";
  }
}

}  // namespace shoal::cli
