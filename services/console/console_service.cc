#include "services/console/console_service.h"

#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "common/base/text.h"
#include "common/fleet/history.h"
#include "common/sim/autopilot.h"
#include "services/common/service.h"

namespace shoal::console {
namespace {

using service::Log;
using service::MonotonicNs;
using shoal::Fixed;

// Raw, non-blocking keyboard for the terminal UI; restores the terminal.
class RawTerminal {
 public:
  RawTerminal() {
    if (tcgetattr(STDIN_FILENO, &saved_) != 0) return;
    termios raw = saved_;
    raw.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO);
    raw.c_cc[VMIN] = 0;
    raw.c_cc[VTIME] = 0;
    ok_ = tcsetattr(STDIN_FILENO, TCSANOW, &raw) == 0;
    std::fputs("\x1b[?25l", stdout);  // hide the cursor
  }
  ~RawTerminal() {
    if (ok_) tcsetattr(STDIN_FILENO, TCSANOW, &saved_);
    std::fputs("\x1b[?25h\n", stdout);
  }
  // 0 if no key; arrows come back as 'U', 'D', 'L', 'R'.
  int Key() {
    unsigned char c[3];
    const ssize_t n = read(STDIN_FILENO, c, sizeof c);
    if (n <= 0) return 0;
    if (n == 3 && c[0] == 0x1b && c[1] == '[') return std::string("ABDC").find(static_cast<char>(c[2])) != std::string::npos
                                                         ? "UDLR"[std::string("ABDC").find(static_cast<char>(c[2]))]
                                                         : 0;
    return c[0];
  }

 private:
  termios saved_{};
  bool ok_ = false;
};

struct Seen {
  msg::RobotStatus status;
  int64_t at = 0;
};

class Console {
  std::stop_token stop_;  // first: set before the readers whose handlers may check it
 public:
  Console(const ConsoleOptions& o, transport::Participant& dds, std::stop_token stop)
      : stop_(std::move(stop)),
        o_(o),
        n_(o.params.robots),
        assignment_(formation::Assignment::For(o.params.kind, n_)),
        pilot_(o.leader.MakePilot()),
        pilot_rng_(formation::PilotRng(o.params.seed)),
        signal_(std::make_shared<transport::Signal>()),
        leader_only_(transport::RobotFilter::Of({0})),
        // Headless, only the leader's pose is needed; the map shows them all.
        pose_r_(dds.CreateReader(transport::topics::kPose, signal_, o.keyboard ? nullptr : &leader_only_)),
        status_r_(dds.CreateReader(transport::topics::kRobotStatus, signal_)),
        clock_r_(dds.CreateReader(transport::topics::kWorldClock, signal_)),
        leader_w_(dds.CreateWriter(transport::topics::kLeaderCommand)),
        formation_w_(dds.CreateWriter(transport::topics::kFormation)),
        controller_w_(dds.CreateWriter(transport::topics::kController)),
        history_(o.event_log, "console", service::InstanceId()),
        poses_(static_cast<size_t>(n_)) {}

  int Run() {
    history_.Record({.event = "start"});
    PublishAssignments();
    if (o_.network) PublishControllers();
    std::unique_ptr<RawTerminal> term;
    if (o_.keyboard) term = std::make_unique<RawTerminal>();
    int64_t last_report = MonotonicNs(), last_draw = 0;
    while (!stop_.stop_requested()) {
      signal_->WaitFor(std::chrono::milliseconds(20));
      const int64_t now = MonotonicNs();
      pose_r_.ForEach([&](const msg::Pose& p) { OnPose(p); });
      status_r_.ForEach([&](const msg::RobotStatus& s) {
        if (s.robot_id >= static_cast<uint32_t>(n_)) return;
        if (auto it = status_.find(s.robot_id); it != status_.end()) ReportLearning(it->second.status, s);
        status_[s.robot_id] = {s, now};
        if (s.batch_host > 0) host_seen_[s.instance] = now;
      });
      clock_r_.ForEach([&](const msg::WorldClock& c) {
        clock_ = c;
        if (c.state == msg::WorldState::kFinished && !finished_) {
          finished_ = true;
          if (!o_.quiet && !o_.keyboard) Log("console", "the world finished at tick " + std::to_string(c.tick));
        }
      });
      if (finished_ && o_.exit_when_finished) break;
      if (term) {
        if (!HandleKeys(*term)) break;
        if (now - last_draw > 200'000'000) {
          Draw(now);
          last_draw = now;
        }
      } else if (!o_.quiet && now - last_report > static_cast<int64_t>(o_.status_period_s * 1e9)) {
        Log("console", Summary(now));
        last_report = now;
      }
    }
    return 0;
  }

 private:
  void PublishAssignments() {
    const double level = formation::RepelLevel(o_.params);
    // Robot 0 too: it follows nobody, but an audio driver following it needs its band.
    for (int i = 0; i < n_; ++i) {
      msg::FormationAssignment a;
      a.robot_id = static_cast<uint32_t>(i);
      a.leader_id = i == 0 ? -1 : assignment_.leader_of[i];
      if (static_cast<size_t>(i) < o_.bands.size()) {
        a.band_low_hz = o_.bands[static_cast<size_t>(i)].lo;
        a.band_high_hz = o_.bands[static_cast<size_t>(i)].hi;
      }
      a.kind = o_.params.kind == formation::Kind::kTree ? msg::FormationKind::kTree : msg::FormationKind::kLine;
      for (int j : assignment_.repel[i]) a.repel_ids.push_back(static_cast<uint32_t>(j));
      a.repel_level = level;
      a.repel_gain = o_.params.kind == formation::Kind::kTree ? o_.params.repel.gain : 0.0;
      a.repel_bearing_gain = o_.params.repel.bearing_gain;
      a.repel_yield_level = o_.params.kind == formation::Kind::kTree ? formation::YieldLevel(o_.params.sim, o_.params.repel) : 0.0;
      a.repel_yield_tie = o_.params.repel.yield_tie;
      a.version = 1;
      formation_w_.Write(a);
    }
    if (!o_.quiet && !o_.keyboard)
      Log("console", std::string(formation::KindName(o_.params.kind)) + " assignments published for robots 1-" +
                         std::to_string(n_ - 1));
  }

  void PublishControllers() {
    for (int i = 1; i < n_; ++i) {
      controller_w_.Write(service::ToWire(o_.network->network, o_.network->provenance, static_cast<uint32_t>(i), 1));
      history_.Record({.event = "sent", .robot = static_cast<uint32_t>(i), .version = 1});
    }
    if (!o_.quiet && !o_.keyboard) Log("console", "network v1 published for robots 1-" + std::to_string(n_ - 1));
  }

  void OnPose(const msg::Pose& p) {
    if (p.robot_id >= static_cast<uint32_t>(n_)) return;
    poses_[p.robot_id] = p;
    if (p.robot_id != 0) return;
    if (answered_ && p.tick == last_.tick) {
      leader_w_.Write(last_);  // the world asks again
      return;
    }
    if (answered_ && p.tick + 50 < last_.tick) {  // a new world started from tick 0
      answered_ = false;
      if (!o_.quiet && !o_.keyboard) Log("console", "a new world started; piloting from tick " + std::to_string(p.tick));
    }
    if (answered_ && p.tick < last_.tick) return;
    const sim::RobotState self{{p.x, p.y}, p.heading, p.speed};
    sim::Action a;
    if (o_.keyboard) {
      a.turn = sim::SteerToward(p.heading, desired_heading_, o_.params.sim);
      a.speed = desired_speed_;
    } else {
      a = pilot_->Next(self, o_.params.sim, pilot_rng_);
    }
    last_ = {0, p.tick, a.turn, a.speed, !o_.keyboard && pilot_->finished()};
    answered_ = true;
    leader_w_.Write(last_);
    if (!o_.keyboard && !desired_set_) {
      desired_heading_ = p.heading;
      desired_set_ = true;
    }
  }

  bool HandleKeys(RawTerminal& term) {
    if (!desired_set_ && answered_) {
      desired_heading_ = poses_[0].heading;
      desired_set_ = true;
    }
    for (int k = term.Key(); k != 0; k = term.Key()) {
      if (k == 'q') return false;
      if (k == 'L') desired_heading_ = sim::WrapAngle(desired_heading_ + M_PI / 12);
      if (k == 'R') desired_heading_ = sim::WrapAngle(desired_heading_ - M_PI / 12);
      if (k == 'U') desired_speed_ = std::min(o_.params.sim.top_speed, desired_speed_ + 0.2);
      if (k == 'D') desired_speed_ = std::max(0.0, desired_speed_ - 0.2);
      if (k == ' ') desired_speed_ = 0;
    }
    return true;
  }

  // A robot's new controller version or learning state, as it happens (the
  // punctuated anytime loop seen from the console).
  void ReportLearning(const msg::RobotStatus& was, const msg::RobotStatus& now) const {
    if (o_.quiet || o_.keyboard) return;
    if (now.surprised > was.surprised)
      Log("console", "robot " + std::to_string(now.robot_id) + ": surprised (" + Graph(now) + ")");
    const bool new_version = was.controller_version != now.controller_version;
    const bool learning = was.observer != now.observer && (Learning(was.observer) || Learning(now.observer));
    if (!new_version && !learning) return;
    Log("console", "robot " + std::to_string(now.robot_id) + ": " + Learned(now));
  }
  static bool Learning(msg::ObserverState s) {
    return s == msg::ObserverState::kRecording || s == msg::ObserverState::kExploring ||
           s == msg::ObserverState::kAsking || s == msg::ObserverState::kLearningOnboard ||
           s == msg::ObserverState::kProbation;
  }
  // "v4 probation (noticed 1, kept 0, rolled back 0, learned onboard 0)"
  static std::string Learned(const msg::RobotStatus& s) {
    return "v" + std::to_string(s.controller_version) + " " + msg::ObserverStateName(s.observer) + " (noticed " +
           std::to_string(s.noticed) + ", kept " + std::to_string(s.kept) + ", rolled back " +
           std::to_string(s.rolled_back) + ", learned onboard " + std::to_string(s.learned_onboard) + ")";
  }

  // "surprise 0.134, cluster 17 (0.93), 2 from the goal, 41 clusters, surprised 1 time(s)"
  static std::string Graph(const msg::RobotStatus& s) {
    if (s.graph_state == msg::GraphState::kNone) return "no graph observer";
    return "surprise " + Fixed(s.graph_surprise, 3) + ", " +
           (s.graph_cluster < 0 ? std::string("nowhere it remembers")
                                : "cluster " + std::to_string(s.graph_cluster) + " (" + Fixed(s.graph_confidence, 2) + ")") +
           ", " + (s.graph_progress < 0 ? std::string("no path") : std::to_string(s.graph_progress) + " from the goal") +
           ", " + std::to_string(s.graph_clusters) + " clusters, surprised " + std::to_string(s.surprised) + " time(s)";
  }

  std::string Summary(int64_t now) const {
    int ready = 0, live = 0, observing = 0, surprised = 0;
    uint64_t refused = 0, kept = 0, rolled_back = 0;
    std::map<uint64_t, int> versions;
    std::map<std::string, int> learning;
    for (const auto& [id, s] : status_) {
      // A batched host reports each of its robots less often; its heartbeat is theirs.
      int64_t at = s.at;
      if (auto it = host_seen_.find(s.status.instance); s.status.batch_host > 0 && it != host_seen_.end())
        at = std::max(at, it->second);
      if (now - at > 2'000'000'000) continue;
      ++live;
      if (s.status.has_assignment && s.status.controller != "none") ++ready;
      versions[s.status.controller_version]++;
      if (Learning(s.status.observer)) learning[msg::ObserverStateName(s.status.observer)]++;
      observing += s.status.graph_state != msg::GraphState::kNone;
      surprised += s.status.graph_state == msg::GraphState::kSurprised;
      refused += s.status.refused_controllers + s.status.refused_readings;
      kept += s.status.kept;
      rolled_back += s.status.rolled_back;
    }
    std::string v, l;
    for (auto [ver, count] : versions) v += (v.empty() ? "" : ", ") + std::to_string(count) + "x v" + std::to_string(ver);
    for (const auto& [state, count] : learning) l += (l.empty() ? "" : ", ") + std::to_string(count) + " " + state;
    char buf[600];
    const std::string graph = observing ? ", graph observers " + std::to_string(observing) + " (" +
                                              std::to_string(surprised) + " surprised)"
                                        : std::string();
    std::snprintf(buf, sizeof buf,
                  "tick %llu: %d/%d robots reporting, %d ready, controllers %s, learning %s, kept %llu, rolled back "
                  "%llu, refused %llu%s",
                  static_cast<unsigned long long>(clock_.tick), live, n_ - 1, ready, v.empty() ? "-" : v.c_str(),
                  l.empty() ? "-" : l.c_str(), static_cast<unsigned long long>(kept),
                  static_cast<unsigned long long>(rolled_back), static_cast<unsigned long long>(refused), graph.c_str());
    return buf;
  }

  void Draw(int64_t now) {
    constexpr int kW = 72, kH = 22;
    double x0 = HUGE_VAL, x1 = -HUGE_VAL, y0 = HUGE_VAL, y1 = -HUGE_VAL;
    for (const auto& p : poses_) {
      x0 = std::min(x0, p.x);
      x1 = std::max(x1, p.x);
      y0 = std::min(y0, p.y);
      y1 = std::max(y1, p.y);
    }
    const double span = std::max({x1 - x0, (y1 - y0) * 2, 20.0});
    const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
    std::vector<std::string> grid(kH, std::string(kW, ' '));
    for (int i = n_ - 1; i >= 0; --i) {
      const auto& p = poses_[i];
      const int gx = static_cast<int>(std::lround((p.x - cx) / span * (kW - 2) + kW / 2.0));
      const int gy = static_cast<int>(std::lround(-(p.y - cy) / span * 2 * (kH - 2) / 2 + kH / 2.0));
      if (gx >= 0 && gx < kW && gy >= 0 && gy < kH) grid[gy][gx] = i == 0 ? 'L' : static_cast<char>('0' + i % 10);
    }
    std::string out = "\x1b[H\x1b[2J shoal console  |  arrows: steer / speed, space: stop, q: quit\n";
    out += "+" + std::string(kW, '-') + "+\n";
    for (const auto& row : grid) out += "|" + row + "|\n";
    out += "+" + std::string(kW, '-') + "+\n";
    char buf[200];
    std::snprintf(buf, sizeof buf, " leader: heading %.0f deg (wanted %.0f), speed %.1f m/s (wanted %.1f), %.0f m across\n",
                  poses_[0].heading * 180 / M_PI, desired_heading_ * 180 / M_PI, poses_[0].speed, desired_speed_, span);
    out += buf;
    out += " " + Summary(now) + "\n";
    for (const auto& [id, s] : status_)
      if (now - s.at < 2'000'000'000)
        out += "  robot " + std::to_string(id) + ": " + Learned(s.status) +
               (s.status.message.empty() ? "" : "; " + s.status.message) + "\n";
    std::fputs(out.c_str(), stdout);
    std::fflush(stdout);
  }

  const ConsoleOptions& o_;
  const int n_;
  formation::Assignment assignment_;
  std::unique_ptr<sim::LeaderPilot> pilot_;
  Rng pilot_rng_;
  std::shared_ptr<transport::Signal> signal_;
  transport::RobotFilter leader_only_;
  transport::Reader<msg::Pose> pose_r_;
  transport::Reader<msg::RobotStatus> status_r_;
  transport::Reader<msg::WorldClock> clock_r_;
  transport::Writer<msg::LeaderCommand> leader_w_;
  transport::Writer<msg::FormationAssignment> formation_w_;
  transport::Writer<msg::Controller> controller_w_;
  fleet::HistoryLog history_;
  std::vector<msg::Pose> poses_;
  std::map<uint32_t, Seen> status_;
  std::map<std::string, int64_t> host_seen_;  // a batched host's last status by instance (monotonic ns)
  msg::WorldClock clock_;
  msg::LeaderCommand last_;
  bool answered_ = false, finished_ = false, desired_set_ = false;
  double desired_heading_ = 0, desired_speed_ = 1.0;
};

}  // namespace

}  // namespace shoal::console

namespace shoal::service {

using namespace shoal::console;

template <>
int Service<console::ConsoleOptions>::Run(std::stop_token stop) {
  Console c(options_, dds_, std::move(stop));
  return c.Run();
}

}  // namespace shoal::service
