// Scenario text, as a service reads it: merged over the built-in scenario
// (ApplyOverrides, as --set does) and turned into every section's
// parameters, each range checked. A refusal is an exception with a reason.

#include <cstddef>
#include <cstdint>
#include <exception>
#include <new>
#include <string>

#include "common/config/config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace shoal::config;
  try {
    LoadedScenario s = LoadScenario("");
    ApplyOverrides(std::string(reinterpret_cast<const char*>(data), size), &s);
    const Source& src = *s.source;
    ToFormationParams(s.msg.formation(), src.Nested(s.msg, "formation"));
    ToTrainParams(s.msg.train(), src.Nested(s.msg, "train"));
    ToDistributedParams(s.msg.distributed(), src.Nested(s.msg, "distributed"));
    ToDeliberatorParams(s.msg.anytime(), src.Nested(s.msg, "anytime"));
    ToLeaderPlan(s.msg.formation(), src.Nested(s.msg, "formation"));
  } catch (const std::bad_alloc&) {
    throw;  // asking for what the input merely claims is a finding, not a refusal
  } catch (const std::exception&) {
  }
  return 0;
}
