#include "common/fleet/claim.h"

#include <algorithm>
#include <optional>
#include <set>
#include <stdexcept>
#include <vector>

namespace shoal::fleet {

ClaimRange ParseClaimRange(const std::string& text) {
  const auto bad = [&](const std::string& why) {
    return std::invalid_argument("claim range '" + text + "': " + why + " (expected FIRST-LAST, ids from 1, e.g. 1-10)");
  };
  const auto number = [&](const std::string& s) -> uint32_t {
    if (s.empty() || s.size() > 9 || s.find_first_not_of("0123456789") != std::string::npos) throw bad("'" + s + "' is not an id");
    return static_cast<uint32_t>(std::stoul(s));
  };
  const size_t dash = text.find('-');
  ClaimRange r;
  r.first = number(dash == std::string::npos ? text : text.substr(0, dash));
  r.last = dash == std::string::npos ? r.first : number(text.substr(dash + 1));
  if (r.first == 0) throw bad("robot 0 is the leader, piloted by the console");
  if (r.first > r.last) throw bad("the first id is above the last");
  if (r.size() > 100000) throw bad("more than 100000 ids");
  return r;
}

std::optional<uint32_t> ChooseId(const ClaimRange& range, const std::string& me, const ClaimView& view) {
  std::set<uint32_t> taken;
  for (const auto& [id, instance] : view.running)
    if (instance != me) taken.insert(id);
  std::vector<std::string> choosing{me};
  for (const auto& [instance, id] : view.claims) {
    if (instance == me) continue;
    if (id == 0)
      choosing.push_back(instance);
    else
      taken.insert(id);
  }
  std::sort(choosing.begin(), choosing.end());
  const size_t rank = static_cast<size_t>(std::find(choosing.begin(), choosing.end(), me) - choosing.begin());
  size_t free_seen = 0;
  for (uint64_t id = range.first; id <= range.last; ++id) {
    if (taken.count(static_cast<uint32_t>(id))) continue;
    if (free_seen++ == rank) return static_cast<uint32_t>(id);
  }
  return std::nullopt;
}

bool MustYield(uint32_t id, const std::string& me, const ClaimView& view) {
  // A robot publishes its status only after its claim held, so a running
  // one always keeps its id; between two fresh claims the lower instance does.
  if (const auto it = view.running.find(id); it != view.running.end() && it->second != me) return true;
  for (const auto& [instance, claimed] : view.claims)
    if (instance != me && claimed == id && instance < me) return true;
  return false;
}

bool StartedBefore(const std::string& a, const std::string& b) {
  const auto start = [](const std::string& s) -> std::optional<uint64_t> {
    const size_t colon = s.rfind(':');
    if (colon == std::string::npos || colon + 1 == s.size() || colon + 21 < s.size()) return std::nullopt;
    if (s.find_first_not_of("0123456789", colon + 1) != std::string::npos) return std::nullopt;
    return std::stoull(s.substr(colon + 1));
  };
  const auto sa = start(a), sb = start(b);
  if (sa && sb && *sa != *sb) return *sa < *sb;
  return a < b;
}

uint64_t ClaimantKey(const std::string& instance) {
  uint64_t h = 1469598103934665603ULL;
  for (const unsigned char c : instance) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

}  // namespace shoal::fleet
