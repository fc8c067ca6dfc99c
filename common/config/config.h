// Loading shoal's configuration (Protobuf text format, idl/proto/shoal/config.proto)
// into the plain parameter structs of the algorithm libraries.
//
// Every failure is a ConfigError whose message is one line a user can act on:
// "FILE:LINE:COLUMN: field = value: what was expected". Unknown or misspelled
// fields and type errors come from the text-format parser; range errors come
// from the libraries' own Validate() (one source of truth for every range) and
// are pointed at the line of the field they name.
#pragma once

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "common/control/classic_logic.h"
#include "common/control/make_controller.h"
#include "common/evaluate/ambiguity.h"
#include "common/evaluate/evaluate.h"
#include "common/evaluate/explore.h"
#include "common/acoustics/band_plan.h"
#include "common/anytime/deliberator.h"
#include "common/formation/formation.h"
#include "common/learn/registry.h"
#include "common/observer/on_robot.h"
#include "common/sim/autopilot.h"
#include "common/train/sim_task.h"
#include "idl/proto/shoal/config.pb.h"
#include <google/protobuf/message.h>

namespace shoal::config {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Where a parsed message came from; keeps the parser's field locations.
class Source {
 public:
  Source(std::string path, std::shared_ptr<const void> tree_owner, const void* tree);
  const std::string& path() const { return path_; }
  // The source of a sub-message `field` of `parent` (its locations, if any);
  // of element `index` when the field is repeated.
  Source Nested(const google::protobuf::Message& parent, const std::string& field, int index = 0) const;
  // "PATH:LINE:COL" of `field` in `m` (searched depth-first), or "PATH".
  std::string Where(const google::protobuf::Message& m, const std::string& field) const;
  [[noreturn]] void Fail(const google::protobuf::Message& m, const std::string& field, const std::string& what) const;
  // Runs `fn`; an std::invalid_argument it throws becomes a ConfigError
  // located at the field named by the message's first word.
  template <class F>
  auto Checked(const google::protobuf::Message& m, F&& fn) const -> decltype(fn()) {
    try {
      return fn();
    } catch (const std::invalid_argument& e) {
      Rethrow(m, e.what());
    }
  }
  // Folder of the file, for resolving relative references.
  std::string dir() const;

 private:
  [[noreturn]] void Rethrow(const google::protobuf::Message& m, const std::string& what) const;
  std::string path_;
  std::shared_ptr<const void> owner_;
  const void* tree_;  // google::protobuf::TextFormat::ParseInfoTree, or null
};

// Parses text format into `msg`. `path` names the text in messages.
Source ParseText(const std::string& text, const std::string& path, google::protobuf::Message* msg);
Source LoadText(const std::string& path, google::protobuf::Message* msg);

// The scenario `shoal demo` runs, compiled into the binary (config/scenarios/demo.txtpb).
const std::string& EmbeddedDemoScenario();
// Built-in courses by name ("two_lap"), compiled in from config/courses/.
bool EmbeddedCourse(const std::string& name, std::string* text);

sim::SimParams ToSimParams(const proto::SimConfig& c, bool collisions_default, const Source& src);
sim::RandomAutopilotParams ToRandomAutopilot(const proto::RandomAutopilotConfig& c, const Source& src);
ga::EliteGaParams ToGaParams(const proto::GaConfig& c, uint64_t seed, const Source& src);
train::TrainParams ToTrainParams(const proto::TrainConfig& c, const Source& src);
formation::FormationParams ToFormationParams(const proto::FormationConfig& c, const Source& src);
control::ClassicLogicParams ToClassicLogic(const proto::ClassicLogicConfig& c, const Source& src);
control::ControllerSettings ToControllerSettings(const proto::ControllerConfig& c, const Source& src);
// Courses named in these are resolved against the scenario file's folder.
evaluate::EvaluationParams ToEvaluationParams(const proto::EvaluateConfig& c, const Source& src);
learn::LearnerParams ToLearnerParams(const proto::LearnerConfig& c, const Source& src);
evaluate::ExploreParams ToExploreParams(const proto::ExploreConfig& c, const Source& src);
evaluate::AmbiguityParams ToAmbiguityParams(const proto::AmbiguityConfig& c, const Source& src);

// True if `ref` names a built-in course rather than a file: no '/' and no '.'.
bool IsCourseName(const std::string& ref);
// A course from a file path, or a built-in one by name.
sim::Course LoadCourse(const std::string& ref, const std::string& relative_to);
sim::Course ToCourse(const proto::Course& c, const Source& src);

// A scenario file, or the embedded demo scenario when `path` is empty.
struct LoadedScenario {
  proto::Scenario msg;
  std::optional<Source> source;
};
LoadedScenario LoadScenario(const std::string& path);
// Parses `overrides` (text format of a Scenario) as "command line", checks its
// values on their own, then merges them into `s`.
void ApplyOverrides(const std::string& overrides, LoadedScenario* s);

// The distributed { } section, every range checked (file:line on failure):
// what the world, the robots and shoal launch take from it.
struct DistributedParams {
  bool lockstep = true;
  int domain = 0;
  double robot_timeout_s = 1, resend_s = 0.2, start_timeout_s = 60, world_timeout_s = 1, start_delay_s = 0;
  int robots_per_process = 1;
  bool batch_hosted = true;
  size_t memory_length = 3000;
  uint32_t pose_every_ticks = 5;
  // Keystore folder, made absolute from the scenario's folder (empty: none),
  // and "PATH:LINE:COL" of the field. Not checked here: a --security flag
  // wins over it (service::TakeScenarioDds checks the one taken).
  std::string security, security_where;
};
DistributedParams ToDistributedParams(const proto::DistributedConfig& c, const Source& src);

// The robots' anytime { } section (common/anytime/deliberator.h).
anytime::DeliberatorParams ToDeliberatorParams(const proto::AnytimeConfig& c, const Source& src);
// anytime { graph { } }: the robot's graph observer (off unless enabled).
observer::RobotGraphParams ToRobotGraphParams(const proto::AnytimeConfig& c, const Source& src);

// The scenario's leader plan (common/sim/autopilot.h).
sim::LeaderPlan ToLeaderPlan(const proto::FormationConfig& c, const Source& src);

// The formation's band plan rules: the acoustics section's, else the dissertation's
// (Table 4.3). The console publishes each robot's band from it.
acoustics::BandPlanParams ToBandPlan(const proto::FormationConfig& c);

}  // namespace shoal::config
