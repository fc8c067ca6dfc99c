// The flags every service's main takes besides its own (--set, --event-log
// and the DDS options) and the scenario they lead to: one place, so that
// the services read a scenario and its distributed { } section alike. A
// library of its own: the services' libraries do not pull in the config stack.
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "common/config/config.h"
#include "services/common/main_util.h"
#include "services/common/service.h"

namespace shoal::service {

struct CommonFlags {
  std::vector<std::string> sets;  // --set, in the order given
  std::string event_log;
  DdsOptions dds;
};

void AddCommonFlags(CLI::App& app, CommonFlags* f);

struct ServiceScenario {
  config::LoadedScenario s;
  config::DistributedParams d;
};

// The scenario at `path` (the built-in demo when empty) with the --set
// overrides merged over it, and its distributed { } section, from which the
// domain and security are taken unless --domain was given (f->dds). Throws
// std::invalid_argument naming the file and field of what is wrong.
ServiceScenario LoadServiceScenario(const CLI::App& app, const std::string& path, CommonFlags* f);

}  // namespace shoal::service
