// shoal record / record inspect / replay: parse, call the recorder or the
// player (services/record), render. The sensor topic goes back out as a
// hardware source, so an unchanged shoal-robot runs on a recorded session as
// it would on microphones.
#include <iostream>
#include <memory>
#include <set>
#include <stdexcept>

#include <sys/resource.h>

#include "common/record/recording.h"
#include "common/record/samples.h"
#include "services/common/service.h"
#include "services/record/player.h"
#include "services/record/recorder.h"
#include "services/record/topic_list.h"
#include "tools/shoal/commands.h"

namespace shoal::cli {
namespace {

// ---------------------------------------------------------------- record

struct RecordOpts {
  service::DdsOptions dds;
  std::vector<std::string> topics{"all"};
  record::RecorderOptions rec;  // all but the topics, resolved when run
};

double CpuSeconds() {
  struct rusage ru {};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
         static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) * 1e-6;
}

int Record(const RecordOpts& o) {
  if (o.rec.out.empty()) throw std::invalid_argument("shoal record: give -o FILE (or shoal record inspect FILE)");
  record::RecorderOptions ro = o.rec;
  ro.topics = record::ResolveTopics(o.topics);
  ro.domain = o.dds.domain;
  ro.say = [](const std::string& line) { std::cerr << line << "\n"; };
  service::StopOnSignal stop_signal;
  auto dds = service::MakeParticipant(o.dds, "shoal-record", "observer");
  const record::RecorderResult r = record::RecordSession(ro, *dds, stop_signal.token());
  char secs[64];
  std::snprintf(secs, sizeof secs, "%.2f s (%.2f s of CPU)", r.seconds, CpuSeconds());
  std::cerr << "recorded " << r.samples << " samples (" << r.bytes << " bytes) in " << secs << " to " << ro.out << "\n";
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
    for (const auto& n : record::ResolveTopics(o.topics)) only.insert(n);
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
  std::vector<std::string> topics;  // empty: the robots' inputs that were recorded
  std::string robots;               // empty: every robot
  std::string source = "hardware";
  record::PlayerOptions play;       // all but the topics and robots, chosen when run
};

void PrintReplay(const record::PlayerOptions& po, const record::ReplayResult& r) {
  char secs[160];
  std::snprintf(secs, sizeof secs, "%.2f s (%.2f s of it waiting for robots to be ready; %.2f s of recording)",
                r.seconds, r.waited_s, r.recording_s);
  std::cout << "replayed " << r.played << " samples of " << po.topics.size() << " topic(s) from " << po.file << " in "
            << secs;
  if (po.step) std::cout << "; " << r.readings << " readings, " << r.resent << " re-sent, " << r.unanswered << " unanswered";
  if (r.ungated > 0) std::cout << "; " << r.ungated << " robot(s) never reported ready";
  std::cout << "\n";
  if (!r.check) return;
  const record::CheckResult& c = *r.check;
  for (const auto& d : c.differences) std::cout << d << "\n";
  std::cout << "check: " << c.recorded << " recorded actions; " << c.same << " identical bit for bit, " << c.differ
            << " differ, " << c.missing << " not answered; " << c.extra << " answers with no recorded action\n";
}

int Replay(const ReplayOpts& o) {
  record::PlayerOptions po = o.play;
  po.Validate();
  if (o.source != "hardware" && o.source != "recorded")
    throw std::invalid_argument("--source " + o.source + ": expected hardware or recorded");
  std::set<std::string> recorded;
  const record::RecordingReader file(po.file);
  for (const auto& t : file.topics()) recorded.insert(t.name);
  const std::vector<std::string> requested = o.topics.empty() ? o.topics : record::ResolveTopics(o.topics);
  po.topics = record::ChooseTopics(recorded, requested, !o.dds.security.empty(),  // $SHOAL_SECURITY fills it too
                                   po.step || po.check, po.step, po.file);
  if (!o.robots.empty())
    for (uint32_t id : service::ParseIds(o.robots)) po.robots.insert(id);
  // Before a participant is made, as the check's own reading of the file would say.
  if (po.check && !recorded.count("shoal/action"))
    throw std::invalid_argument("--check: " + po.file + " has no shoal/action samples to compare with");
  po.hardware = o.source == "hardware";
  po.say = [](const std::string& line) { std::cerr << line << "\n"; };
  service::StopOnSignal stop_signal;
  auto dds = service::MakeParticipant(o.dds, "shoal-replay", "replay");
  const record::ReplayResult r = record::Replay(po, *dds, stop_signal.token());
  PrintReplay(po, r);
  // A failed check says most (exit 1); then a cut or undecodable samples (2).
  int rc = r.check && !r.check->passed() ? 1 : 0;
  if (r.undecodable > 0) {
    std::cerr << "shoal: " << po.file << ": " << r.undecodable << " sample(s) skipped that do not decode, the first "
              << r.first_bad << "\n";
    if (rc == 0) rc = 2;
  }
  if (r.cut) {
    std::cerr << "shoal: " << *r.cut << "; the " << r.samples_read << " samples before it were read\n";
    if (rc == 0) rc = 2;
  }
  return rc;
}

}  // namespace

void AddRecord(CLI::App& app, RunFn* run) {
  auto* rec = app.add_subcommand("record", "Record a session's samples to a file (shoal replay plays it back)");
  auto ro = std::make_shared<RecordOpts>();
  rec->add_option("-o,--output", ro->rec.out, "The recording (written as FILE.part, renamed when done)");
  rec->add_option("--topics", ro->topics, "Topics to record: sensor, action, ... or all")
      ->capture_default_str()
      ->delimiter(',');
  rec->add_option("--seconds", ro->rec.seconds, "Stop after this long (0: when stopped)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 7.0 * 86400));
  rec->add_flag("--until-finished", ro->rec.until_finished, "Stop a second after the world says it finished");
  rec->add_flag("--force", ro->rec.force, "Replace an existing recording");
  rec->add_option("--note", ro->rec.note, "Free text kept in the header");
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
  rep->add_option("file", po->play.file, "The recording (shoal record)")->required();
  rep->add_option("--topics", po->topics,
                  "Topics to play (default: the robots' inputs that were recorded: sensor, world_clock, formation, "
                  "controller; with --security sensor and world_clock)")
      ->delimiter(',');
  rep->add_option("--robots", po->robots, "Play only these robots' samples, \"1-3,5\"");
  rep->add_option("--rate", po->play.rate, "Pace: 1 as recorded, 2 twice as fast, 0 as fast as it goes")->capture_default_str();
  rep->add_flag("--step", po->play.step,
                "Lockstep: each reading waits for its robot's action (re-sent if lost), as a lockstep world does");
  rep->add_flag("--check", po->play.check, "Compare the robots' actions with the recorded ones, bit for bit (exit 1 if any differ)");
  rep->add_option("--source", po->source, "Readings go out as hardware (default) or as recorded")->capture_default_str();
  rep->add_option("--match-wait", po->play.match_wait_s, "Wait this long for a robot to match and be ready")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 600.0));
  rep->add_option("--readers", po->play.readers,
                  "Wait (up to --match-wait) for this many readers of shoal/sensor before playing: the robots' "
                  "processes, and a recorder beside them")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  rep->add_option("--answer-wait", po->play.answer_wait_s, "--step: re-send a reading unanswered after this many s")
      ->capture_default_str()
      ->check(CLI::Range(0.001, 60.0));
  service::AddDdsOptions(*rep, &po->dds);
  rep->callback([po, run] { *run = [po] { return Replay(*po); }; });
}

}  // namespace shoal::cli
