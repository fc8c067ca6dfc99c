// Which robot id a process takes when it was given a range, not an id: a
// robot container scaled by docker-compose v1 has no index of its own, and
// the fleet's robots are one service.
//
// The protocol (carried by services/robot over shoal/robot_claim and
// shoal/robot_status): a claimant announces itself as choosing, listens,
// and then every claimant that heard the same set makes the same split
// without further messages: the ids in the range that no running robot and
// no decided claim holds go, lowest first, to the choosing claimants in the
// order of their instance strings. A claimant that did not hear everyone
// may pick an id another picked too; then the decided claim or running
// robot with the lower instance keeps it and the other chooses again. When
// every id is taken the claimant stands by and chooses again later, so a
// spare container takes over the id of a robot that stops, and never exits
// into a restart loop. Should two robots still run one id (discovery hid
// one from the other), the younger gives way (StartedBefore).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>

namespace shoal::fleet {

struct ClaimRange {
  uint32_t first = 1, last = 1;  // inclusive
  bool Contains(uint32_t id) const { return id >= first && id <= last; }
  uint32_t size() const { return last - first + 1; }
};

// "1-10" or "4": throws std::invalid_argument naming the text otherwise
// (ids from 1, first <= last, at most 100000 ids).
ClaimRange ParseClaimRange(const std::string& text);

// What one claimant has heard, itself excluded.
struct ClaimView {
  std::map<std::string, uint32_t> claims;   // instance -> its id (0: choosing)
  std::map<uint32_t, std::string> running;  // robot id -> the instance its status names
};

// The id `me` takes now, or nothing when every id is taken (stand by).
std::optional<uint32_t> ChooseId(const ClaimRange& range, const std::string& me, const ClaimView& view);

// Whether `me`, having decided on `id`, must give it up: another instance
// runs it, or decided on it too and its instance orders first.
bool MustYield(uint32_t id, const std::string& me, const ClaimView& view);

// Whether instance `a` ("host:pid:start_ns") started before `b`: the older of
// two robots running one id keeps it. Instances without a start time
// compare as text.
bool StartedBefore(const std::string& a, const std::string& b);

// The claim topic's key: 64-bit FNV-1a of the instance string.
uint64_t ClaimantKey(const std::string& instance);

}  // namespace shoal::fleet
