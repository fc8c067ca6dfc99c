// Every topic of common/transport/topics.h by name, for the recorder and the
// player: they choose topics from the command line and a recording's header,
// and need the sample type behind each name.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "common/transport/topics.h"

namespace shoal::record {

// Calls f(topic) with each Topic<T> of topics.h, in its order, until f
// returns true; true if one did. The one list of topics a recording knows.
template <class F>
bool AnyTopic(F&& f) {
  using namespace transport::topics;
  return f(kSensor) || f(kAction) || f(kPose) || f(kLeaderCommand) || f(kWorldClock) || f(kFormation) ||
         f(kController) || f(kRobotStatus) || f(kMemory) || f(kLearnRequest) || f(kLearnStatus) || f(kFarmWorker) ||
         f(kRobotClaim) || f(kSensorBatch) || f(kActionBatch);
}

// Calls f(topic) with the Topic<T> named `name` ("shoal/sensor" or
// "sensor"); false if there is none.
template <class F>
bool WithTopic(std::string_view name, F&& f) {
  return AnyTopic([&](const auto& t) {
    const std::string_view full = t.name;
    if (name != full && name != full.substr(full.find('/') + 1)) return false;
    f(t);
    return true;
  });
}

// Every topic's full name, in AnyTopic's order.
const std::vector<std::string>& AllTopics();

// "sensor" or "shoal/sensor", or "all" -> full topic names, in order, once
// each; throws std::invalid_argument "FLAG NAME: expected one of ..." on an
// unknown one.
std::vector<std::string> ResolveTopics(const std::vector<std::string>& names, const std::string& flag = "--topics");

}  // namespace shoal::record
