// A learn request as a farm worker admits it (services/farm): the learner it
// names, the settings it gives in "key=value ..." text, and the worker's
// budget for them (farm::CheckBudget). The first byte picks the learner from
// the registry or takes the request's own text; the rest fills the request
// field by field (tests/fuzz/fill.h). What is admitted must be within the
// budget; anything else must be refused with an std::invalid_argument.
// Running the learner is not part of it (a second or more per input); the
// memory a request names goes through the wire target's path.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "common/farm/job.h"
#include "common/learn/registry.h"
#include "tests/fuzz/fill.h"

using namespace shoal;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  fuzz::Bytes in(data + 1, size - 1);
  msg::LearnRequest r;
  msg::Fill(in, r);
  static const std::vector<std::string> names = [] {
    std::vector<std::string> all;
    for (const auto& l : learn::Learners()) all.push_back(l.name);
    return all;
  }();
  if (data[0] < names.size()) r.algorithm = names[data[0]];
  try {
    const learn::Learner& l = learn::FindLearner(r.algorithm);
    const learn::Settings s = learn::ParseSettings(l, r.parameters, r.seed);
    farm::CheckBudget(s);
    const farm::JobBudget b;
    // Admitted: within every bound of the budget.
    if (s.grow.ga.population > b.max_population || s.grow.ga.generations > b.max_generations ||
        s.grow.hidden > b.max_hidden ||
        static_cast<double>(s.grow.ga.population) * s.grow.ga.generations > b.max_evaluations)
      std::abort();
  } catch (const std::invalid_argument& e) {
    if (std::getenv("SHOAL_FUZZ_VERBOSE") != nullptr) std::fprintf(stderr, "refused: %s\n", e.what());
  }
  return 0;
}
