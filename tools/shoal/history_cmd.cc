// shoal history check: the fleet's history (every participant's --event-log
// file, merged) against the anytime loop's invariants (common/fleet/history.h).
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "common/fleet/history.h"
#include "tools/shoal/commands.h"

namespace shoal::cli {
namespace {

namespace fs = std::filesystem;

struct CheckOpts {
  std::vector<std::string> paths;
  bool open_ok = false;
};

// Exit 0: every invariant holds; 1: a violation (each printed with the
// event's file:line); 2: a file that cannot be read or is not a history.
int Check(const CheckOpts& o) {
  std::vector<std::string> files;
  for (const std::string& p : o.paths) {
    if (fs::is_directory(p)) {
      std::vector<std::string> in;
      for (const auto& e : fs::directory_iterator(p))
        if (e.is_regular_file() && e.path().extension() == ".jsonl") in.push_back(e.path().string());
      if (in.empty()) throw std::invalid_argument(p + ": no *.jsonl event logs in this folder");
      std::sort(in.begin(), in.end());
      files.insert(files.end(), in.begin(), in.end());
    } else {
      files.push_back(p);
    }
  }
  std::vector<fleet::HistoryEvent> all;
  int torn_total = 0;
  for (const std::string& f : files) {
    int torn = 0;
    auto events = fleet::ReadHistory(f, &torn);
    torn_total += torn;
    all.insert(all.end(), std::make_move_iterator(events.begin()), std::make_move_iterator(events.end()));
  }
  const fleet::HistoryVerdict v = fleet::CheckHistory(all, o.open_ok);
  std::cout << files.size() << " event log(s), " << v.events << " events: " << v.robots << " robot(s) applied "
            << v.applied << " controller(s), " << v.requests << " request(s) acknowledged, " << v.restarts
            << " restart(s), " << torn_total << " line(s) cut by a kill, " << v.gone << " robot(s) counted gone by the world, "
            << v.refused_readings << " run(s) of refused readings\n";
  for (const std::string& s : v.violations) std::cout << "violation: " << s << "\n";
  std::cout << (v.ok() ? "ok: every invariant holds\n" : "FAILED: " + std::to_string(v.violations.size()) + " violation(s)\n");
  return v.ok() ? 0 : 1;
}

}  // namespace

void AddHistory(CLI::App& app, RunFn* run) {
  auto* h = app.add_subcommand("history", "The fleet's history: the services' --event-log files");
  h->require_subcommand(1);
  auto* check = h->add_subcommand("check",
                                  "Check the merged event logs: versions sent before applied and only increasing, "
                                  "acknowledged requests spooled and ended once, one controller per request");
  auto o = std::make_shared<CheckOpts>();
  check->add_option("paths", o->paths, "Event log files, or folders of *.jsonl")->required()->check(CLI::ExistingPath);
  check->add_flag("--open-ok", o->open_ok, "Accept requests still open at the end (a run stopped mid-job)");
  check->callback([o, run] { *run = [o] { return Check(*o); }; });
}

}  // namespace shoal::cli
