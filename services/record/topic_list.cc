#include "services/record/topic_list.h"

#include <algorithm>
#include <stdexcept>

namespace shoal::record {

const std::vector<std::string>& AllTopics() {
  static const std::vector<std::string> all = [] {
    std::vector<std::string> names;
    AnyTopic([&](const auto& t) {
      names.emplace_back(t.name);
      return false;
    });
    return names;
  }();
  return all;
}

std::vector<std::string> ResolveTopics(const std::vector<std::string>& names, const std::string& flag) {
  std::vector<std::string> out;
  const auto add = [&](const std::string& full) {
    if (std::find(out.begin(), out.end(), full) == out.end()) out.push_back(full);
  };
  for (const auto& n : names) {
    if (n == "all") {
      for (const auto& t : AllTopics()) add(t);
      continue;
    }
    std::string full;
    if (!WithTopic(n, [&](const auto& t) { full = t.name; })) {
      std::string known;
      for (const auto& t : AllTopics()) known += t.substr(t.find('/') + 1) + ", ";
      throw std::invalid_argument(flag + " " + n + ": expected one of " + known + "or all");
    }
    add(full);
  }
  return out;
}

}  // namespace shoal::record
