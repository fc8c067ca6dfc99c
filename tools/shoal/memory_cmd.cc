// shoal memory inspect|mirror|drop|merge|csv|notices: look at, extend, cut,
//   join and export memory files (the operations are common/memory's), and
//   replay them through the robot's deliberator (common/anytime).
#include <filesystem>
#include <iostream>

#include "common/anytime/deliberator.h"
#include "common/base/atomic_file.h"
#include "common/learn/principle_parts.h"
#include "common/memory/memory_file.h"
#include "common/memory/memory_ops.h"
#include "tools/shoal/commands.h"
#include "tools/shoal/report.h"

namespace shoal::cli {
namespace {

// The memory's CSV with each pair's principle part (0 rising, 1 stable,
// 2 dropping, 3 fluctuating) as principle parts cuts it, for fig 5.8's
// colours: the plot shows what the learner saw.
std::string CsvWithParts(const memory::MemoryFile& m) {
  const std::string csv = memory::MemoryCsv(m);
  const auto parts = learn::PartPerPair(m.pairs, {});
  std::string out;
  size_t row = 0, pos = 0;
  while (pos < csv.size()) {
    const size_t end = csv.find('\n', pos);
    out += csv.substr(pos, end - pos);
    out += row == 0 ? ",part" : "," + std::to_string(static_cast<int>(parts[row - 1]));
    out += '\n';
    ++row;
    pos = end + 1;
  }
  return out;
}

void PrintStats(const memory::MemoryFile& m, const std::string& path) {
  const memory::MemoryStats st = memory::Summarise(m.pairs);
  const auto& h = m.header;
  std::cout << path << ": " << st.pairs << " sensor/action pairs over " << Fixed(st.seconds, 2) << " s (dt "
            << h.dt << " s)\n"
            << "  robot " << h.robot << ", recorded by " << (h.recorder.empty() ? "?" : h.recorder) << " under '"
            << h.controller << "', " << h.scenario << ", seed " << h.seed << ", " << h.created_utc << "\n";
  auto pct = [&](size_t k) { return st.pairs ? Fixed(100.0 * static_cast<double>(k) / static_cast<double>(st.pairs), 1) : "0"; };
  std::cout << "  actions: left " << st.actions[0] << " (" << pct(st.actions[0]) << " %), straight " << st.actions[1]
            << " (" << pct(st.actions[1]) << " %), right " << st.actions[2] << " (" << pct(st.actions[2]) << " %)\n"
            << "  intensity: min " << st.intensity_min << ", mean " << st.intensity_mean << ", max "
            << st.intensity_max << "\n"
            << "  goal trend step to step: rising " << st.rising << ", dropping " << st.dropping << ", unchanged "
            << st.stable << "\n"
            << "  usable left/right difference (>= 5 %): " << Fixed(100 * st.usable_fraction, 1)
            << " % of pairs\n"
            << "  ground-truth poses: " << (st.with_pose == st.pairs && st.pairs ? "yes (simulator)" : "no") << "\n";
}

}  // namespace

namespace {

struct MemoryOpts {
  std::string in, out, plot, action;
  std::vector<std::string> ins;
};
using Opts = std::shared_ptr<MemoryOpts>;

void AddInspect(CLI::App* cmd, const Opts& o, RunFn* run) {
  auto* inspect = cmd->add_subcommand("inspect", "Print a memory's header and statistics; plot its path (figs 5.2, 5.3, 5.8)");
  inspect->add_option("file", o->in, "Memory file")->required();
  inspect->add_option("--plot", o->plot, "Write PREFIX_path.png and PREFIX_intensity.png");
  inspect->callback([o, run] {
    *run = [o] {
      const memory::MemoryFile m = memory::LoadMemory(o->in);
      PrintStats(m, o->in);
      if (!o->plot.empty()) {
        const std::string csv = o->plot + "_memory.csv";
        WriteFileAtomic(csv, CsvWithParts(m));
        if (Plot("plot_memory.py", csv, o->plot)) std::cout << "plots: " << o->plot << "_path.png, " << o->plot << "_intensity.png\n";
        std::filesystem::remove(csv);
      }
      return 0;
    };
  });
}

void AddMirror(CLI::App* cmd, const Opts& o, RunFn* run) {
  auto* mirror = cmd->add_subcommand("mirror", "Append each pair's mirror image (§5.4): ears swapped, left <-> right");
  mirror->add_option("file", o->in, "Memory file")->required();
  mirror->add_option("-o,--out", o->out, "Output memory file")->required();
  mirror->callback([o, run] {
    *run = [o] {
      memory::MemoryFile m = memory::LoadMemory(o->in);
      m.pairs = memory::WithMirrors(m.pairs);
      m.header.recorder += " + mirrored";
      memory::SaveMemory(o->out, m);
      PrintStats(m, o->out);
      return 0;
    };
  });
}

void AddDrop(CLI::App* cmd, const Opts& o, RunFn* run) {
  auto* drop = cmd->add_subcommand("drop", "Remove every pair of one action (a memory lacking, say, right turns)");
  drop->add_option("file", o->in, "Memory file")->required();
  drop->add_option("--action", o->action, "left, straight or right")->required()->check(CLI::IsMember({"left", "straight", "right"}));
  drop->add_option("-o,--out", o->out, "Output memory file")->required();
  drop->callback([o, run] {
    *run = [o] {
      memory::MemoryFile m = memory::LoadMemory(o->in);
      const int8_t a = o->action == "left" ? -1 : o->action == "right" ? 1 : 0;
      m.pairs = memory::WithoutAction(m.pairs, a);
      if (m.pairs.empty()) throw std::runtime_error(o->in + ": every pair is " + o->action + "; nothing would be left");
      m.header.recorder += " - " + o->action;
      memory::SaveMemory(o->out, m);
      PrintStats(m, o->out);
      return 0;
    };
  });
}

void AddMerge(CLI::App* cmd, const Opts& o, RunFn* run) {
  auto* merge = cmd->add_subcommand("merge", "Join memories into one (later ones after a tick gap, so no learner joins across)");
  merge->add_option("files", o->ins, "Memory files, in order")->required()->expected(2, -1);
  merge->add_option("-o,--out", o->out, "Output memory file")->required();
  merge->callback([o, run] {
    *run = [o] {
      std::vector<memory::MemoryFile> files;
      for (const auto& f : o->ins) files.push_back(memory::LoadMemory(f));
      const memory::MemoryFile m = memory::MergeMemories(files, o->ins);
      memory::SaveMemory(o->out, m);
      PrintStats(m, o->out);
      return 0;
    };
  });
}

void AddCsv(CLI::App* cmd, const Opts& o, RunFn* run) {
  auto* csv = cmd->add_subcommand("csv", "Write a memory as CSV (one row per pair)");
  csv->add_option("file", o->in, "Memory file")->required();
  csv->add_option("-o,--out", o->out, "CSV file (default: standard output)");
  csv->callback([o, run] {
    *run = [o] {
      const memory::MemoryFile m = memory::LoadMemory(o->in);
      if (o->out.empty()) std::cout << memory::MemoryCsv(m);
      else WriteFileAtomic(o->out, memory::MemoryCsv(m));
      return 0;
    };
  });
}

struct NoticeOpts {
  std::vector<std::string> files;
  std::string scenario, overrides;
};

// The goal failures the deliberator would notice in each memory, as if the
// robot had lived it (the steps after noticing are skipped: it watches on).
// For choosing anytime { } thresholds: false alarms on healthy memories,
// delay on faulty ones.
int Notices(const NoticeOpts& o) {
  config::LoadedScenario s = config::LoadScenario(o.scenario);
  ApplyOverrides(o.overrides, &s);
  anytime::DeliberatorParams p = config::ToDeliberatorParams(s.msg.anytime(), s.source->Nested(s.msg, "anytime"));
  p.enabled = true;
  std::vector<std::vector<std::string>> rows = {{"memory", "pairs", "noticed", "first at tick", "why"}};
  size_t total = 0;
  for (const std::string& f : o.files) {
    const memory::MemoryFile m = memory::LoadMemory(f);
    anytime::Deliberator d(p, m.header.dt);
    size_t n = 0;
    std::string first_tick = "-", why;
    for (const auto& q : m.pairs) {
      const anytime::Step st = d.OnReading(q.tick, q.left, q.right);
      if (st == anytime::Step::kNoticed && n++ == 0) first_tick = std::to_string(q.tick), why = d.last_reason();
      if (st == anytime::Step::kAsk) d.GaveUp(q.tick);
    }
    total += n;
    rows.push_back({f, std::to_string(m.pairs.size()), std::to_string(n), first_tick, why});
  }
  PrintTable(rows);
  std::cout << total << " goal failure(s) noticed in " << o.files.size() << " memories\n";
  return 0;
}

void AddNotices(CLI::App* cmd, RunFn* run) {
  auto* n = cmd->add_subcommand("notices", "Replay memories through the robot's deliberator: the goal failures it would notice");
  auto o = std::make_shared<NoticeOpts>();
  n->add_option("files", o->files, "Memory files")->required();
  n->add_option("--scenario", o->scenario, "Its anytime { } thresholds (default: the built-in demo's, i.e. the defaults)");
  n->add_option("--set", o->overrides, "Fields to override, text format: 'anytime { low_fraction: 0.5 }'");
  n->callback([o, run] { *run = [o] { return Notices(*o); }; });
}

}  // namespace

void AddMemory(CLI::App& app, RunFn* run) {
  auto* cmd = app.add_subcommand("memory", "Recent-memory files: inspect, mirror, drop, merge, csv, notices");
  cmd->require_subcommand(1);
  auto o = std::make_shared<MemoryOpts>();
  AddInspect(cmd, o, run);
  AddMirror(cmd, o, run);
  AddDrop(cmd, o, run);
  AddMerge(cmd, o, run);
  AddCsv(cmd, o, run);
  AddNotices(cmd, run);
}

}  // namespace shoal::cli
