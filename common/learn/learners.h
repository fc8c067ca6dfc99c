// The memory learners by name with their default parameters, for tools that
// run them all side by side (shoal study, shoal bench learn).
#pragma once

#include <span>
#include <string>
#include <vector>

#include "common/learn/learn.h"
#include "common/memory/recent_memory.h"

namespace shoal::learn {

// reactive, principle-parts, sensor-prediction, cluster-graph: the learners
// that need nothing but a recent memory.
const std::vector<std::string>& MemoryLearners();

// The training set `name` makes of the memory, and the fitness the GA grows
// it with. Throws std::invalid_argument for an unknown name, and as the
// learner does for a memory it cannot use.
TrainingSet DefaultSet(const std::string& name, std::span<const memory::SensorActionPair> memory, Fitness* fitness);

// The fitness each learner's set is grown with: sensor prediction's
// predicted gain, else the percentage per class of §5.5.1 — for the reactive
// learner too (the seed's §5.3 counts all examples alike, Fitness::kFraction):
// a memory with straight approaches holds mostly "straight" positives, and by
// count a network that never turns scores best.
Fitness DefaultFitness(const std::string& name);

// The GA each learner is grown with by default: population 30, stopping
// after 50 generations without a better network, 200 at most — except sensor
// prediction, whose fitness is flat (a network scores by summed predicted
// gains over a few hundred elements, and early GA stalls leave lopsided
// networks), and whose set is small enough to afford population 60 and 100
// generations of patience; and the reactive, principle-parts and cluster-graph
// learners, population 100 and 100 generations of patience: smaller
// populations settle for a network that gets one turn class right and not its
// mirror. Reactive followers from such networks lose the leader at the first
// turn they cannot make; principle-parts ones, on ears exactly equal with the
// level falling, go straight (front/back ambiguity: 16 of 20 memories resolve
// it at 100, 8 of 20 at 60). The cluster graph was only measured at 30 with
// the seed's windows (4 of 20) and at 100 (README).
GrowParams DefaultGrow(const std::string& name);

}  // namespace shoal::learn
