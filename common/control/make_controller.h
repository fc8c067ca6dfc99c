// Controllers by name, so that `shoal formation`, `shoal evaluate`,
// `shoal explore` and the robot service all offer the same set:
//
//   classic | behavior | random | pattern | purposeful | network:FILE
//
// (a bare FILE with a '/' or a '.' in it is a network too).
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "common/base/rng.h"
#include "common/control/behavior.h"
#include "common/control/classic_logic.h"
#include "common/control/controller.h"
#include "common/control/explorers.h"
#include "common/control/network_controller.h"
#include "common/nn/network.h"

namespace shoal::control {

struct ControllerSettings {
  ClassicLogicParams classic;
  BehaviorParams behavior;
  ExplorerParams explorer;
  NetworkControllerParams network;
};

struct ControllerSpec {
  std::string kind;  // classic, behavior, random, pattern, purposeful, network
  std::string network_path;
  std::shared_ptr<const nn::Network> network;
  // Controllers made outside this library (kind "qtable": a Q-learning
  // policy, common/learn) come with their own factory.
  std::function<std::unique_ptr<Controller>(const BodyLimits&)> custom;
  // What a report calls it: the kind, or the network's file name.
  std::string label() const;
  bool is_explorer() const { return kind == "random" || kind == "pattern" || kind == "purposeful"; }
};

// Loads the network of a network spec and checks it fits a follower.
// Throws std::runtime_error naming the spec (and the file) on failure.
ControllerSpec ParseControllerSpec(const std::string& text);
const char* ControllerKinds();  // for help texts

// `rng` feeds the explorers; the others ignore it.
std::unique_ptr<Controller> MakeController(const ControllerSpec& spec, const BodyLimits& body, double dt,
                                           const ControllerSettings& settings, Rng rng);

}  // namespace shoal::control
