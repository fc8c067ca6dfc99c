// Who of the farm's workers owns a learn request: rendezvous hashing over the
// workers a worker believes alive. Every worker computes the same owner from
// the same set, without messages; when a worker dies the others drop it from
// their sets after the heartbeat deadline, and its requests fall to the
// survivors (each to one, the next in that request's order) while every other
// request keeps its owner.
//
// Liveness is each worker's own view: a heartbeat heard within `deadline_ns`
// (shoal/farm_worker, 4 Hz). DDS's liveliness QoS is not used for it: Fast
// DDS 2.9 reports lost liveliness late. Two workers that disagree (one has
// not heard the other) may both think they own a request and both run it;
// that costs work, never a second controller, because a job's result is a
// function of its spooled request and memory alone (a seeded GA) and its
// version is the one the robot named.
#pragma once

#include <cstdint>
#include <map>
#include <vector>

namespace shoal::farm {

// The owner of `request_id` among `live` (not empty).
uint32_t OwnerOf(uint64_t request_id, const std::vector<uint32_t>& live);
// `live` ordered by preference for `request_id`: the owner first, then who
// takes over if it dies, and so on.
std::vector<uint32_t> Succession(uint64_t request_id, std::vector<uint32_t> live);

class Membership {
 public:
  Membership(uint32_t self, int64_t deadline_ns) : self_(self), deadline_ns_(deadline_ns) {}
  // A heartbeat of `worker` at `now_ns` (monotonic); `stopping`: it leaves,
  // its requests go to the others now rather than at the deadline.
  void Heard(uint32_t worker, int64_t now_ns, bool stopping);
  // Self and every worker heard within the deadline, ascending.
  std::vector<uint32_t> Live(int64_t now_ns) const;
  bool Owns(uint64_t request_id, int64_t now_ns) const { return OwnerOf(request_id, Live(now_ns)) == self_; }
  uint32_t self() const { return self_; }

 private:
  struct Seen {
    int64_t at = 0;
    bool stopping = false;
  };
  uint32_t self_;
  int64_t deadline_ns_;
  std::map<uint32_t, Seen> seen_;
};

}  // namespace shoal::farm
