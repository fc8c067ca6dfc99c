// Every learner of a follower by name, in one list: what it learns from, its
// parameters with their defaults, how it makes its training set, and the
// fitness and GA it is grown with. The command line (shoal learn, shoal
// study, shoal bench) and the coming learning farm all go through it, so a
// learner added here is offered everywhere at once.
//
// A learner turns its input into a TrainingSet (learn.h); GrowNetwork then
// grows a winner-take-all network on it. Nothing here is ever tried on the
// robot.
#pragma once

#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "common/base/parallel.h"
#include "common/learn/cluster_graph.h"
#include "common/learn/learn.h"
#include "common/learn/onboard.h"
#include "common/learn/principle_parts.h"
#include "common/learn/reactive.h"
#include "common/learn/robot_model.h"
#include "common/learn/sensor_prediction.h"
#include "common/memory/memory_file.h"
#include "common/nn/network.h"
#include "common/train/sim_task.h"

namespace shoal::learn {

// What a learner learns from.
enum class LearnerInput {
  kMemory,          // a robot's recent memory of sensor/action pairs (shoal explore, shoal-robot --save-memory)
  kTeacherSamples,  // readings a teacher labelled with the source's sector (shoal explore --teach)
  kSimModel,        // a simulated model of the robot, tried in the simulator (the farm's ga-sim)
};

// ga-sim's own settings.
struct SimModelParams {
  // Its tests start from the scenario's train { } start distance up to this
  // far behind the leader (m; train::TaskParams::start_distance_max): a robot
  // asks the farm when it has lost its leader, and of followers grown from
  // 1 m only, as chapter 3's, 3 in 5 lose one 8 m away (measured in
  // services/README.md). Above 0 it replaces the range of the scenario's
  // train { }; 0: the scenario's train { } as it is.
  double start_distance_max = 20;
  void Validate() const;
  bool operator==(const SimModelParams&) const = default;
};

// Every learner's own settings side by side; each learner reads its part and
// the shared switches. Default-constructed: every learner's defaults.
struct LearnerParams {
  ReactiveParams reactive;
  PrincipleParams principle_parts;
  SensorPredictionParams sensor_prediction;
  ClusterGraphParams cluster_graph;
  OnboardParams onboard;
  SimModelParams sim_model;
  bool mirror = true;  // mirrored examples for every learner (§5.4); overrides each part's own
  bool operator==(const LearnerParams&) const = default;
};

// The input as a learner sees it: the pairs, and the file's header when they
// were loaded from one (null when made in this process).
struct LearnInput {
  std::span<const memory::SensorActionPair> pairs;
  const memory::MemoryHeader* header = nullptr;
  std::string name = "memory";  // for messages: the file's path
};

// A learner's training set with what it reports of making it.
struct BuiltSet {
  TrainingSet set;
  std::string summary;     // what the learner found in its input, one line for people (ends in "\n")
  std::string parameters;  // "key=value ..." of the learner's settings, for the network's provenance
  std::optional<ClusterGraph> graph;  // the cluster graph's graph, kept for an observer
  std::string hint;        // with no examples: what the learner would need, for the error ("" none)
};

// What a learner of a simulated model gets: the model fitted to the robot,
// the chapter-3 training it varies (the scenario's train { }), and the
// network the robot runs, which the GA starts from when it has the shape
// `base` asks for (anytime learning: the population starts from what works).
struct SimInput {
  RobotModel model;
  train::TrainParams base;
  const nn::Network* start = nullptr;
};

struct SimLearned {
  nn::Network network;
  ga::GaResult ga;
  nn::Provenance provenance;
};

struct Settings;

struct Learner {
  std::string name;         // as `shoal learn --algorithm` takes it
  std::string section;      // of the dissertation
  std::string description;  // one line
  std::string learning;     // Table 7.1's kind of learning
  LearnerInput input = LearnerInput::kMemory;
  // The GA and fitness it is grown with unless told otherwise.
  GrowParams grow;
  // Throws std::invalid_argument naming the parameter and its range.
  std::function<void(const LearnerParams&)> validate;
  // kMemory, kTeacherSamples: the training set. Throws std::invalid_argument for an input it cannot use.
  std::function<BuiltSet(const LearnInput&, const LearnerParams&)> build;
  // kSimModel: the whole job.
  std::function<SimLearned(const SimInput&, const Settings&, ThreadPool&, const ga::ProgressFn&)> grow_in_sim{};
};

// Every learner, in the order of Table 7.1.
const std::vector<Learner>& Learners();
// Throws std::invalid_argument "learner 'x': expected a, b or c".
const Learner& FindLearner(const std::string& name);
// The names of the learners that take `input`, in order.
std::vector<std::string> LearnerNames(LearnerInput input);
// "a, b or c": for help and messages.
std::string JoinNames(const std::vector<std::string>& names);

// A setting a user can give a learner by flag (or a farm request by name):
// the one description of it, from which help and defaults are made.
struct LearnerOption {
  enum class Kind { kInt, kDouble, kFlag };
  std::string flag;                  // "--threshold"
  std::string negation;              // a flag's opposite, "--one-action-dropping"; empty: none
  std::string help;                  // without the default: that is generated
  std::vector<std::string> learners; // whose setting it is; empty: every learner's
  Kind kind = Kind::kDouble;
  std::function<void(LearnerParams&, double)> set;  // a flag sets 1 (given) or 0 (its negation)
  std::function<double(const LearnerParams&, const std::string& learner)> get;  // that learner's value
  // Help text after the default: "(default 4; cluster graph 6)" when the
  // learners' defaults differ, from default-constructed parameters.
  std::string DefaultText() const;
};
const std::vector<LearnerOption>& LearnerOptions();

// The training set `learner` makes of `input`. Validates the parameters
// first. Throws std::invalid_argument as the learner does.
BuiltSet BuildSet(const Learner& learner, const LearnInput& input, const LearnerParams& params);

// What the set and input lack, as warnings for the user: actions the memory
// never took or that the set has no example of (Completeness), and a memory
// not recorded by a teacher given to a learner of teacher's samples.
std::vector<std::string> InputWarnings(const Learner& learner, const LearnInput& input, const TrainingSet& set,
                                       bool mirrored);

// "share", "per-class", "reward"; ParseFitness takes the first two (reward
// is sensor prediction's own) and throws std::invalid_argument otherwise.
std::string FitnessName(Fitness f);
Fitness ParseFitness(const std::string& name);

// Throws std::runtime_error "NAME: no training examples ..." for an empty set.
void RequireExamples(const LearnInput& input, const TrainingSet& set, const std::string& hint = "");

// The network's provenance: the learner, its settings and the GA's, the score.
nn::Provenance LearnedProvenance(const Learner& learner, const BuiltSet& built, const GrowParams& grow,
                                 const GrowResult& grown, bool mirrored);

// A learner's settings and GA as one line of text, "key=value ..." (a farm
// request's parameters, a robot's anytime { learner_parameters }): the keys
// are the learner options' flags without "--" (a flag alone, or key=0/1),
// and population, generations, stall, hidden, fitness, balance and restarts
// for the GA. The
// GA is the learner's own (`learner.grow`) with what is given; its seed is
// `seed`. Throws std::invalid_argument "parameters: 'key': ..." naming the
// key and what was expected.
struct Settings {
  LearnerParams params;
  GrowParams grow;
};
Settings ParseSettings(const Learner& learner, const std::string& text, uint64_t seed);

// The whole job without the I/O: build the set and grow a network on it.
// Throws std::invalid_argument for bad parameters and std::runtime_error
// "NAME: no training examples ..." for an input this learner cannot use.
struct Learned {
  BuiltSet built;
  GrowResult grown;
  nn::Provenance provenance;
};
Learned LearnFollower(const Learner& learner, const LearnInput& input, const LearnerParams& params,
                      const GrowParams& grow, ThreadPool& pool, const ga::ProgressFn& progress = {});

}  // namespace shoal::learn
