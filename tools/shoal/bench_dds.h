#pragma once

#include <string>
#include <vector>

namespace shoal::cli {

struct BenchDdsOptions {
  std::string network;
  std::string out_dir = "reports/bench-dds";
  int robots = 20;               // followers, one process each, for the real-time table
  double seconds = 300;          // real-time run length
  std::vector<int> lockstep_procs = {1, 5, 20};
  double lockstep_seconds = 60;  // simulated
  int hosted = 1000;             // robots in one process (0: skip the hosted table)
  double hosted_seconds = 10;    // simulated, each batched lockstep run
  double hosted_unbatched_seconds = 2;  // simulated: a sample per robot runs at ~2 ticks/s
  double hosted_rt_seconds = 30;  // each real-time run
  int hosted_procs = 10;          // host processes for the 1 000-across and 10 000 rows
  bool hosted_large = false;      // also 10 x hosted robots across hosted_procs processes, lockstep
  int domain = 60;
  int rt_priority = 0;           // > 0: also measure the real-time runs under SCHED_FIFO
};

void BenchDds(const BenchDdsOptions& o);

struct BenchSecurityOptions {
  std::string network;
  std::string out_dir = "reports/bench-security";
  int robots = 5;                // followers, one process each
  double seconds = 30;           // each real-time run
  double lockstep_seconds = 60;  // each lockstep run, simulated
  int rounds = 3;                // every setting once per round, interleaved; medians over rounds
  int domain = 61;
  std::vector<std::string> dds = {"fastdds", "cyclonedds"};  // each measured against itself with security off
};
// DDS-Security's cost: the same runs with security off and with keystores
// (tools/make-certs) that sign every topic, encrypt the learning loop's
// (mixed, the default) and encrypt every topic.
void BenchSecurity(const BenchSecurityOptions& o);

struct BenchRecordOptions {
  std::string network;
  std::string out_dir = "reports/bench-record";
  int robots = 4;                // followers, one process each
  double lockstep_seconds = 60;  // each run, simulated
  int rounds = 4;                // every setting once per round, interleaved; medians over rounds
  int domain = 62;
};
// What a recorder costs a lockstep run (shoal launch --record): ticks per
// second and reading -> action latency with no recorder, one taking every
// topic and one taking the robots' inputs and actions; and what each
// recording lost (common/record/README.md).
void BenchRecord(const BenchRecordOptions& o);

struct BenchDiscoveryOptions {
  std::vector<int> participants = {20, 100, 200};
  std::vector<std::string> dds = {"fastdds", "fastdds-server", "cyclonedds"};
  double timeout_s = 120;  // a group not all matched by then is reported as such
  int domain = 63;         // each group takes its own, 3 apart (Fast DDS's ports of 200 participants span 3 domains')
  std::string out_dir = "reports/bench-discovery";
};
// Discovery time, memory and CPU per participant with N participants on one
// machine, each a process with a robot's endpoints.
void BenchDiscovery(const BenchDiscoveryOptions& o);

// One participant of BenchDiscovery (the hidden --discovery-peer-of mode):
// writes its times, memory and CPU to `report` once it has matched all
// `participants` (itself included), then waits to be stopped.
struct DiscoveryPeerOptions {
  int participants = 0, index = 0, domain = 63;
  std::string dds = "fastdds", report;
  double timeout_s = 120;
};
int DiscoveryPeer(const DiscoveryPeerOptions& o);

}  // namespace shoal::cli
