#include "common/learn/learners.h"

#include "common/learn/cluster_graph.h"
#include "common/learn/principle_parts.h"
#include "common/learn/reactive.h"
#include "common/learn/sensor_prediction.h"

namespace shoal::learn {

const std::vector<std::string>& MemoryLearners() {
  static const std::vector<std::string> names = {"reactive", "principle-parts", "sensor-prediction", "cluster-graph"};
  return names;
}

TrainingSet DefaultSet(const std::string& name, std::span<const memory::SensorActionPair> m, Fitness* fitness) {
  *fitness = DefaultFitness(name);
  if (name == "reactive") return ReactiveSet(m, {});
  if (name == "principle-parts") return PrincipleSet(m, {});
  if (name == "sensor-prediction") return SensorPredictionSet(m, {});
  if (name == "cluster-graph") return ClusterGraphSet(m, {});
  throw std::invalid_argument("learner '" + name + "': expected reactive, principle-parts, sensor-prediction or cluster-graph");
}

Fitness DefaultFitness(const std::string& name) {
  return name == "sensor-prediction" ? Fitness::kReward : Fitness::kPercentPerClass;
}

GrowParams DefaultGrow(const std::string& name) {
  GrowParams gp;
  gp.ga.population = 30;
  gp.ga.generations = 200;
  gp.ga.stall_generations = 50;
  if (name == "sensor-prediction") {
    gp.ga.population = 60;
    gp.ga.stall_generations = 100;
  }
  if (name == "reactive" || name == "principle-parts" || name == "cluster-graph") {
    gp.ga.population = 100;
    gp.ga.stall_generations = 100;
  }
  return gp;
}

}  // namespace shoal::learn
