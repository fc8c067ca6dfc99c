#include "common/control/make_controller.h"

#include <filesystem>
#include <stdexcept>

#include "common/nn/network_file.h"

namespace shoal::control {

const char* ControllerKinds() { return "classic, behavior, random, pattern, purposeful or network:FILE"; }

std::string ControllerSpec::label() const {
  if (kind != "network" && kind != "qtable") return kind;
  return kind + ":" + std::filesystem::path(network_path).filename().string();
}

ControllerSpec ParseControllerSpec(const std::string& text) {
  ControllerSpec s;
  if (text == "classic" || text == "behavior" || text == "random" || text == "pattern" || text == "purposeful") {
    s.kind = text;
    return s;
  }
  std::string path;
  if (text.rfind("network:", 0) == 0) path = text.substr(8);
  else if (text.find_first_of("/.") != std::string::npos) path = text;
  else throw std::runtime_error("controller '" + text + "': expected " + ControllerKinds());
  if (path.empty()) throw std::runtime_error("controller '" + text + "': network: needs a file, e.g. network:net.pb");
  s.kind = "network";
  s.network_path = path;
  try {
    s.network = std::make_shared<const nn::Network>(nn::LoadNetwork(path).network);
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("controller ") + e.what());
  }
  try {
    NetworkController check(s.network, {});
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  return s;
}

std::unique_ptr<Controller> MakeController(const ControllerSpec& spec, const BodyLimits& body, double dt,
                                           const ControllerSettings& st, Rng rng) {
  if (spec.custom) return spec.custom(body);
  if (spec.kind == "classic") return std::make_unique<ClassicLogicController>(st.classic, body);
  if (spec.kind == "behavior") return std::make_unique<BehaviorController>(st.behavior, body, dt);
  if (spec.kind == "random") return std::make_unique<RandomExplorer>(st.explorer, body, dt, rng);
  if (spec.kind == "pattern") return std::make_unique<PatternExplorer>(st.explorer, body, dt, rng);
  if (spec.kind == "purposeful") return std::make_unique<PurposefulRandomExplorer>(st.explorer, body, rng);
  if (spec.kind == "network" && spec.network) return std::make_unique<NetworkController>(spec.network, body, st.network);
  throw std::invalid_argument("controller '" + spec.kind + "': expected " + ControllerKinds());
}

}  // namespace shoal::control
