#include "common/config/config.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include <cctype>
#include <filesystem>

#include "common/acoustics/render.h"
#include "common/base/atomic_file.h"
#include "config/embedded_config.h"

namespace shoal::config {

using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::TextFormat;
using Tree = TextFormat::ParseInfoTree;

namespace {

const Tree* AsTree(const void* p) { return static_cast<const Tree*>(p); }

// Depth-first search for `name` among the fields set in `m`.
bool FindLocation(const Message& m, const Tree* tree, const std::string& name, int* line, int* col) {
  if (!tree) return false;
  std::vector<const FieldDescriptor*> fields;
  m.GetReflection()->ListFields(m, &fields);
  for (const FieldDescriptor* f : fields) {
    if (f->name() == name) {
      const auto loc = tree->GetLocation(f, f->is_repeated() ? 0 : -1);
      if (loc.line >= 0) {
        *line = loc.line;
        *col = loc.column;
        return true;
      }
    }
  }
  for (const FieldDescriptor* f : fields) {
    if (f->cpp_type() != FieldDescriptor::CPPTYPE_MESSAGE) continue;
    const auto* r = m.GetReflection();
    const int count = f->is_repeated() ? r->FieldSize(m, f) : 1;
    for (int i = 0; i < count; ++i) {
      const Message& sub = f->is_repeated() ? r->GetRepeatedMessage(m, f, i) : r->GetMessage(m, f);
      if (FindLocation(sub, tree->GetTreeForNested(f, f->is_repeated() ? i : -1), name, line, col)) return true;
    }
  }
  return false;
}

formation::TreeRepulsion ToTreeRepulsion(const proto::TreeRepulsionConfig& c) {
  formation::TreeRepulsion r;
  r.distance = c.distance_m();
  r.gain = c.gain();
  r.bearing_gain = c.bearing_gain();
  r.yield_distance = c.yield_distance_m();
  r.yield_tie = c.yield_tie();
  return r;
}

struct FirstError : google::protobuf::io::ErrorCollector {
  std::string first;
  void AddError(int line, int col, const std::string& msg) override {
    if (first.empty()) first = std::to_string(line + 1) + ":" + std::to_string(col + 1) + ": " + msg;
  }
};

}  // namespace

Source::Source(std::string path, std::shared_ptr<const void> owner, const void* tree)
    : path_(std::move(path)), owner_(std::move(owner)), tree_(tree) {}

Source Source::Nested(const Message& parent, const std::string& field, int index) const {
  const FieldDescriptor* f = parent.GetDescriptor()->FindFieldByName(field);
  const bool present = f && (!f->is_repeated() || (index >= 0 && index < parent.GetReflection()->FieldSize(parent, f)));
  const Tree* sub = (tree_ && present) ? AsTree(tree_)->GetTreeForNested(f, f->is_repeated() ? index : -1) : nullptr;
  return Source(path_, owner_, sub);
}

std::string Source::Where(const Message& m, const std::string& field) const {
  int line = -1, col = -1;
  if (FindLocation(m, AsTree(tree_), field, &line, &col))
    return path_ + ":" + std::to_string(line + 1) + ":" + std::to_string(col + 1);
  return path_;
}

void Source::Fail(const Message& m, const std::string& field, const std::string& what) const {
  throw ConfigError(Where(m, field) + ": " + what);
}

void Source::Rethrow(const Message& m, const std::string& what) const {
  // The libraries' messages start with the field they are about ("population = 1: ...",
  // "min_steps/max_steps: ..."): look up the first of the names.
  size_t end = 0;
  while (end < what.size() && (std::isalnum(static_cast<unsigned char>(what[end])) || what[end] == '_')) ++end;
  throw ConfigError(Where(m, what.substr(0, end)) + ": " + what);
}

std::string Source::dir() const {
  const auto parent = std::filesystem::path(path_).parent_path();
  return parent.empty() ? "." : parent.string();
}

Source ParseText(const std::string& text, const std::string& path, Message* msg) {
  auto tree = std::make_shared<Tree>();
  TextFormat::Parser parser;
  FirstError errors;
  parser.RecordErrorsTo(&errors);
  parser.WriteLocationsTo(tree.get());
  if (!parser.ParseFromString(text, msg)) throw ConfigError(path + ":" + errors.first);
  const void* raw = tree.get();
  return Source(path, std::shared_ptr<const void>(tree, raw), raw);
}

Source LoadText(const std::string& path, Message* msg) {
  std::string text;
  try {
    text = ReadFile(path);
  } catch (const std::runtime_error& e) {
    throw ConfigError(e.what());
  }
  return ParseText(text, path, msg);
}

const std::string& EmbeddedDemoScenario() {
  static const std::string s(embedded::kDemoScenario);
  return s;
}

bool EmbeddedCourse(const std::string& name, std::string* text) {
  for (const auto& c : embedded::kCourses) {
    if (name == c.name) {
      *text = c.text;
      return true;
    }
  }
  return false;
}

sim::SimParams ToSimParams(const proto::SimConfig& c, bool collisions_default, const Source& src) {
  sim::SimParams p;
  p.dt = c.dt_s();
  p.top_speed = c.top_speed_mps();
  p.max_turn_rate = c.max_turn_rate_dps() * M_PI / 180.0;
  p.sensor_offset = c.sensor_offset_m();
  p.sensor_angle = c.sensor_angle_deg() * M_PI / 180.0;
  p.left_gain = c.left_gain();
  p.right_gain = c.right_gain();
  p.ambient_volume = c.ambient_volume();
  p.speed_volume_gain = c.speed_volume_gain();
  p.near_field = c.near_field_m();
  p.sensor_noise = c.sensor_noise();
  p.collisions = c.has_collisions() ? c.collisions() : collisions_default;
  p.collision_radius = c.collision_radius_m();
  src.Checked(c, [&] { p.Validate(); });
  return p;
}

sim::RandomAutopilotParams ToRandomAutopilot(const proto::RandomAutopilotConfig& c, const Source& src) {
  sim::RandomAutopilotParams p;
  p.min_speed_fraction = c.min_speed_fraction();
  p.max_speed_fraction = c.max_speed_fraction();
  p.min_hold = c.min_hold_s();
  p.max_hold = c.max_hold_s();
  p.max_heading_change = c.max_heading_change_deg() * M_PI / 180.0;
  src.Checked(c, [&] { p.Validate(); });
  return p;
}

ga::EliteGaParams ToGaParams(const proto::GaConfig& c, uint64_t seed, const Source& src) {
  ga::EliteGaParams p;
  p.population = c.population();
  p.elite_fraction = c.elite_fraction();
  p.mutation_rate = c.mutation_rate();
  p.mutation_magnitude = c.mutation_magnitude();
  p.generations = c.generations();
  p.stall_generations = c.stall_generations();
  p.crossover = c.crossover() == proto::UNIFORM ? ga::Crossover::kUniform : ga::Crossover::kOnePoint;
  p.seed = seed;
  src.Checked(c, [&] { p.Validate(); });
  if (c.threads() < 0) src.Fail(c, "threads", "threads = " + std::to_string(c.threads()) + ": expected >= 0 (0 = all cores)");
  return p;
}

train::TrainParams ToTrainParams(const proto::TrainConfig& c, const Source& src) {
  train::TrainParams p;
  auto& t = p.task;
  t.task = c.task() == proto::SEEK ? train::Task::kSeek : train::Task::kFollow;
  t.sim = ToSimParams(c.sim(), /*collisions_default=*/false, src.Nested(c, "sim"));
  t.leader = ToRandomAutopilot(c.leader(), src.Nested(c, "leader"));
  t.min_steps = c.min_steps();
  t.max_steps = c.max_steps();
  t.start_distance = c.start_distance_m();
  t.start_distance_max = c.start_distance_max_m();
  t.start_heading_jitter = c.start_heading_jitter_deg() * M_PI / 180.0;
  t.tests = c.tests_per_evaluation();
  t.seek_min_distance = c.seek_min_distance_m();
  t.seek_max_distance = c.seek_max_distance_m();
  t.seek_area_weight = c.seek_area_weight();
  t.sibling_pair = c.sibling_pair();
  t.repel = ToTreeRepulsion(c.repel());
  t.contact_penalty = c.contact_penalty_m();
  t.reversal_penalty = c.reversal_penalty_m_s();
  t.keep_distance = c.keep_distance_m();
  t.too_close_weight = c.too_close_weight();
  src.Checked(c, [&] { t.Validate(); });
  // Both shape only the sibling-pair test; set without it they would be
  // silently ignored, and the user would believe they grew a tree follower.
  for (const char* f : {"repel", "contact_penalty_m"})
    if (!c.sibling_pair() && c.GetReflection()->HasField(c, c.GetDescriptor()->FindFieldByName(f)))
      src.Fail(c, f, std::string(f) + " is used only by the sibling-pair test: set sibling_pair: true, or remove it");
  if (c.has_too_close_weight() && c.keep_distance_m() == 0)
    src.Fail(c, "too_close_weight", "too_close_weight is used only with keep_distance_m > 0: set it, or remove this");
  if (c.sessions() < 1) src.Fail(c, "sessions", "sessions = " + std::to_string(c.sessions()) + ": expected >= 1");
  p.ga = ToGaParams(c.ga(), c.seed(), src.Nested(c, "ga"));
  p.shape.inputs = 2;
  p.shape.outputs = 2;
  p.shape.hidden = c.network().hidden();
  p.shape.input_max = c.network().input_max();
  const Source net_src = src.Nested(c, "network");
  // The network library's own range, reported at the field.
  try {
    p.shape.Validate();
  } catch (const std::invalid_argument& e) {
    net_src.Fail(c.network(), "hidden", std::string("hidden = ") + std::to_string(c.network().hidden()) + ": " + e.what());
  }
  if (!(c.network().input_max() > 0))
    net_src.Fail(c.network(), "input_max", "input_max: expected > 0");
  return p;
}

observer::RobotGraphParams ToRobotGraphParams(const proto::AnytimeConfig& a, const Source& parent) {
  observer::RobotGraphParams p;
  if (!a.has_graph()) return p;
  const proto::GraphObserverConfig& c = a.graph();
  const Source src = parent.Nested(a, "graph");
  p.enabled = c.enabled();
  p.build_after_s = c.build_after_s();
  p.skip_s = c.skip_s();
  p.notice = c.notice();
  p.graph.situation_length = c.situation_length();
  p.observer.surprise_threshold = c.surprise_threshold();
  p.observer.surprise_s = c.surprise_s();
  p.observer.locate_similarity = c.locate_similarity();
  p.observer.predict_similarity = c.predict_similarity();
  src.Checked(c, [&] {
    try {
      p.Validate();
    } catch (const std::invalid_argument& e) {
      // "graph.skip_s: ..." / "observer.surprise_s: ..." -> the field's own name.
      std::string what = e.what();
      for (const char* prefix : {"graph.", "observer."})
        if (what.rfind(prefix, 0) == 0) what = what.substr(std::string(prefix).size());
      throw std::invalid_argument(what);
    }
  });
  return p;
}

anytime::DeliberatorParams ToDeliberatorParams(const proto::AnytimeConfig& c, const Source& src) {
  anytime::DeliberatorParams p;
  p.enabled = c.enabled();
  p.goal.smoothing_s = c.smoothing_s();
  p.goal.trend_s = c.trend_s();
  p.low_level = c.low_level();
  p.low_fraction = c.low_fraction();
  p.reference_s = c.reference_s();
  p.low_s = c.low_s();
  p.lost_level = c.lost_level();
  p.lost_s = c.lost_s();
  p.warmup_s = c.warmup_s();
  p.record_s = c.record_s();
  p.explore = c.explore();
  p.farm_timeout_s = c.farm_timeout_s();
  p.onboard_fallback = c.onboard_fallback();
  p.probation_s = c.probation_s();
  p.probation_tolerance = c.probation_tolerance();
  p.settle_s = c.settle_s();
  p.learner = c.learner();
  p.learner_parameters = c.learner_parameters();
  p.onboard_learner = c.onboard_learner();
  p.onboard_parameters = c.onboard_parameters();
  p.lockstep_delay_s = c.lockstep_delay_s();
  p.upload_retry_s = c.upload_retry_s();
  p.hold_ack_s = c.hold_ack_s();
  p.hold_max_s = c.hold_max_s();
  src.Checked(c, [&] {
    try {
      p.Validate();
    } catch (const std::invalid_argument& e) {
      // "anytime.low_s: ..." -> "low_s: ...", so that the error points at the field.
      const std::string what = e.what();
      throw std::invalid_argument(what.rfind("anytime.", 0) == 0 ? what.substr(8) : what);
    }
    // The learners must exist, and their settings parse, before a robot starts.
    learn::ParseSettings(learn::FindLearner(p.learner), p.learner_parameters, 1);
    learn::ParseSettings(learn::FindLearner(p.onboard_learner), p.onboard_parameters, 1);
  });
  return p;
}

DistributedParams ToDistributedParams(const proto::DistributedConfig& c, const Source& src) {
  DistributedParams p;
  p.lockstep = c.clock() == proto::LOCKSTEP;
  p.domain = c.domain();
  if (p.domain < 0 || p.domain > 232) src.Fail(c, "domain", "domain = " + std::to_string(p.domain) + ": expected 0..232");
  auto positive = [&](const char* field, double v) {
    if (!(v > 0)) src.Fail(c, field, std::string(field) + ": expected > 0");
    return v;
  };
  p.robot_timeout_s = positive("robot_timeout_s", c.robot_timeout_s());
  p.resend_s = positive("resend_s", c.resend_s());
  p.start_timeout_s = positive("start_timeout_s", c.start_timeout_s());
  p.world_timeout_s = positive("world_timeout_s", c.world_timeout_s());
  p.start_delay_s = c.start_delay_s();
  if (!(p.start_delay_s >= 0 && p.start_delay_s < p.start_timeout_s))
    src.Fail(c, "start_delay_s", "start_delay_s = " + std::to_string(p.start_delay_s) +
                                     ": expected 0 up to less than start_timeout_s (" + std::to_string(p.start_timeout_s) +
                                     ")");
  p.robots_per_process = c.robots_per_process();
  p.batch_hosted = c.batch_hosted();
  if (p.robots_per_process < 1)
    src.Fail(c, "robots_per_process", "robots_per_process = " + std::to_string(p.robots_per_process) + ": expected >= 1");
  if (c.memory_length() == 0) src.Fail(c, "memory_length", "memory_length = 0: expected at least 1 pair");
  p.memory_length = c.memory_length();
  if (c.pose_every_ticks() == 0) src.Fail(c, "pose_every_ticks", "pose_every_ticks = 0: expected >= 1");
  p.pose_every_ticks = c.pose_every_ticks();
  if (!c.security().empty()) {
    const std::filesystem::path k(c.security());
    p.security = (k.is_absolute() ? k : std::filesystem::absolute(std::filesystem::path(src.dir()) / k))
                     .lexically_normal()
                     .string();
    p.security_where = src.Where(c, "security");
  }
  return p;
}

control::ClassicLogicParams ToClassicLogic(const proto::ClassicLogicConfig& c, const Source& src) {
  control::ClassicLogicParams p;
  p.on_center = c.on_center();
  p.stop_intensity = c.stop_intensity();
  p.cruise_fraction = c.cruise_fraction();
  p.turn_fraction = c.turn_fraction();
  src.Checked(c, [&] { p.Validate(); });
  return p;
}

control::ControllerSettings ToControllerSettings(const proto::ControllerConfig& c, const Source& src) {
  control::ControllerSettings s;
  s.classic = ToClassicLogic(c.classic(), src.Nested(c, "classic"));
  const proto::BehaviorConfig& b = c.behavior();
  const Source bsrc = src.Nested(c, "behavior");
  s.behavior.follow = ToClassicLogic(b.follow(), bsrc.Nested(b, "follow"));
  s.behavior.follow_level = b.follow_level();
  s.behavior.seek_on_center = b.seek_on_center();
  s.behavior.seek_min_on_center = b.seek_min_on_center();
  s.behavior.gradient_window = b.gradient_window_s();
  s.behavior.seek_drop = b.seek_drop();
  s.behavior.search_drop = b.search_drop();
  s.behavior.fluctuation = b.fluctuation();
  s.behavior.hold_off = b.hold_off_s();
  bsrc.Checked(b, [&] { s.behavior.Validate(); });
  const proto::ExplorerConfig& e = c.explorer();
  s.explorer.turn_fraction = e.turn_fraction();
  s.explorer.purposeful_turn_fraction = e.purposeful_turn_fraction();
  s.explorer.cruise_fraction = e.cruise_fraction();
  s.explorer.random_min_hold = e.random_min_hold_s();
  s.explorer.random_max_hold = e.random_max_hold_s();
  s.explorer.equal_margin = e.equal_margin();
  s.explorer.decide_every = e.decide_every();
  s.explorer.pattern = e.pattern();
  s.explorer.no_right_turns = e.no_right_turns();
  src.Nested(c, "explorer").Checked(e, [&] { s.explorer.Validate(); });
  if (!(c.degrees_per_turn() > 0 && c.degrees_per_turn() <= 90))
    src.Fail(c, "degrees_per_turn", "degrees_per_turn = " + std::to_string(c.degrees_per_turn()) + ": expected 0 < deg <= 90");
  s.network.degrees_per_turn = c.degrees_per_turn();
  if (!(c.stop_intensity() > 0))
    src.Fail(c, "stop_intensity", "stop_intensity = " + std::to_string(c.stop_intensity()) + ": expected > 0");
  s.network.stop_intensity = c.stop_intensity();
  if (!(c.switch_margin() >= 0 && c.switch_margin() < 1))
    src.Fail(c, "switch_margin", "switch_margin = " + std::to_string(c.switch_margin()) + ": expected 0 <= margin < 1");
  s.network.switch_margin = c.switch_margin();
  return s;
}

namespace {

sim::Course CourseOf(const google::protobuf::Message& m, const std::string& field, const std::string& ref,
                     const Source& src) {
  try {
    return LoadCourse(ref, src.dir());
  } catch (const ConfigError&) {
    throw;
  } catch (const std::exception& e) {
    src.Fail(m, field, e.what());
  }
}

}  // namespace

evaluate::EvaluationParams ToEvaluationParams(const proto::EvaluateConfig& c, const Source& src) {
  evaluate::EvaluationParams p;
  p.sim = ToSimParams(c.sim(), /*collisions_default=*/true, src.Nested(c, "sim"));
  p.course = CourseOf(c, "course", c.course(), src);
  p.start_distance = c.start_distance_m();
  p.align_deg = c.align_deg();
  p.align_hold = c.align_hold_s();
  p.oscillation_band_deg = c.oscillation_band_deg();
  p.lost_distance = c.lost_leader_distance_m();
  p.sample_period = c.sample_period_s();
  p.max_duration = c.max_minutes() * 60.0;
  p.run_on = c.run_on_s();
  p.reversal_deadband = c.reversal_deadband();
  p.seed = c.seed();
  if (c.seeds() < 1) src.Fail(c, "seeds", "seeds = " + std::to_string(c.seeds()) + ": expected >= 1");
  src.Checked(c, [&] { p.Validate(); });
  return p;
}

learn::LearnerParams ToLearnerParams(const proto::LearnerConfig& c, const Source& src) {
  learn::LearnerParams p;
  p.mirror = c.mirror();
  const proto::ReactiveConfig& r = c.reactive();
  p.reactive.threshold = r.threshold();
  p.reactive.step = r.step();
  p.reactive.positives_only = r.positives_only();
  src.Nested(c, "reactive").Checked(r, [&] { p.reactive.Validate(); });
  const proto::PrinciplePartsConfig& pp = c.principle_parts();
  p.principle_parts.history = pp.history();
  p.principle_parts.min_run = pp.min_run();
  p.principle_parts.trend_window = pp.trend_window();
  p.principle_parts.stable_band = pp.stable_band();
  p.principle_parts.borrow_gap = pp.borrow_gap();
  p.principle_parts.dropping_any_action = pp.dropping_any_action();
  p.principle_parts.stride = pp.stride();
  src.Nested(c, "principle_parts").Checked(pp, [&] { p.principle_parts.Validate(); });
  const proto::SensorPredictionConfig& sp = c.sensor_prediction();
  p.sensor_prediction.codebook_size = sp.codebook_size();
  p.sensor_prediction.situation_length = sp.situation_length();
  p.sensor_prediction.step = sp.step();
  p.sensor_prediction.epochs = sp.epochs();
  p.sensor_prediction.learning_rate = sp.learning_rate();
  p.sensor_prediction.neighbourhood = sp.neighbourhood();
  src.Nested(c, "sensor_prediction").Checked(sp, [&] { p.sensor_prediction.Validate(); });
  const proto::ClusterGraphConfig& cg = c.cluster_graph();
  p.cluster_graph.situation_length = cg.situation_length();
  p.cluster_graph.rbf_threshold = cg.rbf_threshold();
  p.cluster_graph.path_steps = cg.path_steps();
  p.cluster_graph.stride = cg.stride();
  p.cluster_graph.floyd_max_clusters = cg.floyd_max_clusters();
  p.cluster_graph.goal_cluster = cg.goal_cluster();
  p.cluster_graph.goal_intensity = cg.goal_intensity();
  p.cluster_graph.balance = cg.balance();
  src.Nested(c, "cluster_graph").Checked(cg, [&] { p.cluster_graph.Validate(); });
  return p;
}

evaluate::ExploreParams ToExploreParams(const proto::ExploreConfig& c, const Source& src) {
  evaluate::ExploreParams p;
  p.sim = ToSimParams(c.sim(), /*collisions_default=*/false, src.Nested(c, "sim"));
  p.seconds = c.seconds();
  p.source = c.source() == proto::MOVING    ? evaluate::SourceMotion::kMoving
             : c.source() == proto::PASSING ? evaluate::SourceMotion::kPassing
                                            : evaluate::SourceMotion::kStationary;
  p.passing.half_length = c.passing().half_length_m();
  p.passing.max_offset = c.passing().max_offset_m();
  p.passing.min_speed = c.passing().min_speed_mps();
  p.passing.max_speed = c.passing().max_speed_mps();
  src.Nested(c, "passing").Checked(c.passing(), [&] { p.passing.Validate(p.sim); });
  p.source_pilot = ToRandomAutopilot(c.source_pilot(), src.Nested(c, "source_pilot"));
  p.start_distance = c.start_distance_m();
  p.info_radius = c.info_radius_m();
  p.seed = c.seed();
  src.Checked(c, [&] { p.Validate(); });
  return p;
}

evaluate::AmbiguityParams ToAmbiguityParams(const proto::AmbiguityConfig& c, const Source& src) {
  evaluate::AmbiguityParams p;
  p.sim = ToSimParams(c.sim(), /*collisions_default=*/false, src.Nested(c, "sim"));
  if (c.speed_mps_size() > 0) p.speeds.assign(c.speed_mps().begin(), c.speed_mps().end());
  p.start_distance = c.start_distance_m();
  p.run_past = c.run_past_m();
  p.follow_deg = c.follow_deg();
  p.warm_up = c.warm_up_s();
  p.symmetric_deg = c.symmetric_deg();
  p.symmetric_m = c.symmetric_m();
  p.seed = c.seed();
  src.Checked(c, [&] { p.Validate(); });
  return p;
}

formation::FormationParams ToFormationParams(const proto::FormationConfig& c, const Source& src) {
  formation::FormationParams p;
  p.kind = c.kind() == proto::TREE ? formation::Kind::kTree : formation::Kind::kLine;
  p.robots = c.robots();
  if (!(c.minutes() > 0)) src.Fail(c, "minutes", "minutes = " + std::to_string(c.minutes()) + ": expected > 0");
  p.duration = c.minutes() * 60.0;
  p.sim = ToSimParams(c.sim(), /*collisions_default=*/true, src.Nested(c, "sim"));
  p.start_spacing = c.start_spacing_m();
  p.start_heading_jitter = c.start_heading_jitter_deg() * M_PI / 180.0;
  p.lost_leader_distance = c.lost_leader_distance_m();
  if (c.settle_s() < 0) src.Fail(c, "settle_s", "settle_s = " + std::to_string(c.settle_s()) + ": expected >= 0");
  p.settle_time = c.settle_s();
  p.sample_period = c.sample_period_s();
  p.repel = ToTreeRepulsion(c.repel());
  p.seed = c.seed();
  for (const proto::WorldEventConfig& e : c.events()) {
    formation::WorldEvent w;
    w.at_s = e.at_s();
    w.robot = e.robot();
    if (e.has_left_gain()) w.left_gain = e.left_gain();
    if (e.has_right_gain()) w.right_gain = e.right_gain();
    if (e.has_sensor_noise()) w.sensor_noise = e.sensor_noise();
    p.events.push_back(w);
  }
  src.Checked(c, [&] { p.Validate(); });
  if (c.has_acoustics() && c.events_size() > 0)
    src.Fail(c, "events", "events: the acoustic rendering mode takes no events (they set the analytic ears' gains)");
  if (c.has_acoustics()) {
    const proto::AcousticsConfig& a = c.acoustics();
    acoustics::RenderParams r;
    r.sample_rate = a.sample_rate_hz();
    r.chirp.duration = a.chirp_s();
    r.chirp.period = a.chirp_period_s();
    r.chirp.ramp = a.ramp_s();
    r.chirp.amplitude = a.amplitude();
    r.bands = ToBandPlan(c);
    r.harmonic_level = a.harmonic_level();
    r.noise = a.noise();
    r.speed_of_sound = a.speed_of_sound_mps();
    r.spreading = a.cylindrical() ? acoustics::Spreading::kCylindrical : acoustics::Spreading::kSpherical;
    r.listener.update_hz = a.update_hz();
    r.listener.average_s = a.average_s();
    if (a.has_wall())
      r.wall = acoustics::Wall{{a.wall().x_m(), a.wall().y_m()}, {a.wall().nx(), a.wall().ny()}, a.wall().reflection()};
    r.seed = a.has_seed() ? a.seed() : c.seed();  // the microphones' noise follows the formation's seed
    const Source asrc = src.Nested(c, "acoustics");
    if (p.sim.sensor_noise > 0)
      src.Nested(c, "sim").Fail(c.sim(), "sensor_noise",
                                "sensor_noise is the analytic ears' noise; with acoustics { } set acoustics.noise instead");
    asrc.Checked(a, [&] {
      // Built once here so that every band (and its harmonic) is checked against
      // the sample rate before anything runs.
      std::vector<int> chain(static_cast<size_t>(p.robots));
      for (int i = 0; i < p.robots; ++i) chain[static_cast<size_t>(i)] = i - 1;
      (void)acoustics::AcousticEars(r, p.sim, chain);
    });
    p.ears = acoustics::AcousticEarsFactory(r, p.sim);
  }
  return p;
}

sim::Course ToCourse(const proto::Course& c, const Source& src) {
  sim::Course k;
  k.name = c.name();
  bool any_speed = false;
  for (const auto& w : c.waypoint()) any_speed |= w.has_speed_mps();
  for (const auto& w : c.waypoint()) {
    k.waypoints.push_back({w.x(), w.y()});
    if (any_speed) k.segment_speed.push_back(w.speed_mps());
  }
  k.crosses_itself = c.crosses_itself();
  k.closed = c.closed();
  k.laps = c.laps();
  k.speed = c.speed_mps();
  k.arrive_radius = c.arrive_radius_m();
  k.run_out = c.run_out_m();
  src.Checked(c, [&] { k.Validate(); });
  return k;
}

bool IsCourseName(const std::string& ref) {
  return ref.find('/') == std::string::npos && ref.find('.') == std::string::npos;
}

sim::Course LoadCourse(const std::string& ref, const std::string& relative_to) {
  proto::Course c;
  std::string text;
  if (IsCourseName(ref) && EmbeddedCourse(ref, &text)) {
    const Source src = ParseText(text, "built-in course " + ref, &c);
    return ToCourse(c, src);
  }
  const std::filesystem::path p(ref);
  const std::string path = p.is_absolute() ? ref : (std::filesystem::path(relative_to) / p).string();
  const Source src = LoadText(path, &c);
  return ToCourse(c, src);
}

LoadedScenario LoadScenario(const std::string& path) {
  LoadedScenario s;
  if (path.empty()) {
    s.source = ParseText(EmbeddedDemoScenario(), "built-in demo scenario", &s.msg);
  } else {
    s.source = LoadText(path, &s.msg);
  }
  return s;
}

void ApplyOverrides(const std::string& overrides, LoadedScenario* s) {
  if (overrides.empty()) return;
  proto::Scenario o;
  const Source src = ParseText(overrides, "command line", &o);
  // Flag values are checked on their own first, so that an error names the flag's value
  // rather than a line of the file it replaces.
  if (o.has_train()) {
    // The switches other fields depend on come from the scenario when the
    // overrides leave them out: `too_close_weight: 8` is fine where the
    // scenario keeps a distance.
    proto::TrainConfig t = o.train();
    if (!t.has_keep_distance_m() && s->msg.train().has_keep_distance_m())
      t.set_keep_distance_m(s->msg.train().keep_distance_m());
    if (!t.has_sibling_pair() && s->msg.train().has_sibling_pair()) t.set_sibling_pair(s->msg.train().sibling_pair());
    (void)ToTrainParams(t, src.Nested(o, "train"));
  }
  if (o.has_formation()) {
    proto::FormationConfig f = o.formation();
    if (f.leader_case() == proto::FormationConfig::kCourse) f.clear_course();
    (void)ToFormationParams(f, src.Nested(o, "formation"));
  }
  s->msg.MergeFrom(o);
}

acoustics::BandPlanParams ToBandPlan(const proto::FormationConfig& c) {
  if (!c.has_acoustics()) return {};
  const proto::AcousticsConfig& a = c.acoustics();
  return {a.band_lo_hz(), a.band_hi_hz(), a.band_width_hz(), a.band_guard_hz(), a.avoid_harmonics()};
}

sim::LeaderPlan ToLeaderPlan(const proto::FormationConfig& cfg, const Source& src) {
  sim::LeaderPlan plan;
  plan.loop = cfg.loop_course();
  if (cfg.leader_case() == proto::FormationConfig::kCourse) {
    try {
      plan.course = LoadCourse(cfg.course(), src.dir());
    } catch (const ConfigError&) {
      throw;
    } catch (const std::exception& e) {
      src.Fail(cfg, "course", e.what());
    }
    plan.start_heading = plan.course->start_heading();
    plan.start = plan.course->waypoints[0];
  }
  plan.random = ToRandomAutopilot(cfg.random_leader(), src.Nested(cfg, "random_leader"));
  return plan;
}

}  // namespace shoal::config
