// What every shoal service process shares: DDS selection flags, stop on
// SIGINT/SIGTERM as a stop token, one-line logs, robot id lists, and the one
// conversion between stored networks (common/nn) and the wire's Controller.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <atomic>
#include <memory>
#include <stop_token>
#include <thread>
#include <string>
#include <vector>

#include "common/memory/memory_file.h"
#include "common/nn/network.h"
#include "common/transport/transport.h"
#include "common/transport/wire.h"

namespace shoal::service {

struct DdsOptions {
  std::string dds;                 // empty: $SHOAL_DDS or the build default
  int domain = 0;
  std::string fast_transport = "udp";
  int rt_priority = 0;             // > 0: SCHED_FIFO at this priority (needs CAP_SYS_NICE)
  std::string discovery_server;    // HOST[:PORT]; empty: multicast discovery (or Fast DDS's own ROS_DISCOVERY_SERVER)
  std::string security;            // keystore (tools/make-certs); empty: no DDS-Security
  std::string enclave;             // the identity in it; empty: the process's own (MakeParticipant)
};
void AddDdsOptions(CLI::App& app, DdsOptions* o);
// The scenario's distributed { domain security } where the command line (and,
// for the keystore, $SHOAL_SECURITY) said nothing: `domain_given` is whether
// --domain was; `where` locates the scenario's security field. Throws
// std::invalid_argument (security::CheckKeystoreFolder) if the keystore it
// takes is missing.
void TakeScenarioDds(bool domain_given, int domain, const std::string& security, const std::string& where,
                     DdsOptions* o);
// Throws std::invalid_argument / std::runtime_error with a one-line reason.
// With a keystore, the participant's identity is `o.enclave`, else
// `default_enclave`, else its name without "shoal-" (world, console,
// robot-3, farm-2, audio).
std::unique_ptr<transport::Participant> MakeParticipant(const DdsOptions& o, const std::string& name,
                                                        const std::string& default_enclave = "");

// SIGINT and SIGTERM become a stop request instead of killing the process,
// so that services leave DDS cleanly (no shared-memory segments left
// behind). It blocks both signals in the calling thread, and so in every
// thread started after it (the middleware's too), and takes them on a thread
// of its own. Make one in main() before the participant; services take its
// token, and tests pass a token of their own instead.
class StopOnSignal {
 public:
  StopOnSignal();
  ~StopOnSignal();
  StopOnSignal(const StopOnSignal&) = delete;
  StopOnSignal& operator=(const StopOnSignal&) = delete;
  std::stop_token token() const { return source_.get_token(); }

 private:
  std::stop_source source_;
  std::atomic<bool> closing_{false};
  std::thread waiter_;
};

// A service: its options and the participant it runs on. Each service
// declares and defines its own Run (explicit specializations in its header
// and .cc), which returns when `stop` is requested or its work is done.
template <class Options, class Result = int>
class Service {
 public:
  Service(const Options& options, transport::Participant& dds) : options_(options), dds_(dds) {}
  Result Run(std::stop_token stop);

 private:
  Options options_;
  transport::Participant& dds_;
};

// A service's Run returns this when it wants a fresh participant: with
// DDS-Security, Fast DDS 2.9.1 now and then never matches a secure pair of
// participants (common/security/README.md), and a new participant shakes
// hands anew. main() then makes a new participant and runs again.
inline constexpr int kExitRejoin = 4;
// How long a secure robot or world hears no one before it rejoins.
inline constexpr double kSecureRejoinS = 8;

int64_t NowNs();         // CLOCK_REALTIME, ns (stamps on the wire)
int64_t MonotonicNs();   // CLOCK_MONOTONIC, ns (intervals)
// "host:pid:start" — tells two claimants of one robot id apart; call once per claimant.
std::string InstanceId();

// Logs one line to stderr: "[who] message".
void Log(const std::string& who, const std::string& message);

// "3", "1-99", "1-4,7,9-10" -> ids in order. Throws std::invalid_argument
// "ids = 'x': expected ..." on anything else, a reversed range or repeats.
std::vector<uint32_t> ParseIds(const std::string& text);

msg::Controller ToWire(const nn::Network& net, const nn::Provenance& prov, uint32_t robot_id, uint64_t version);
// Throws std::invalid_argument naming what is wrong with the sample.
nn::Network FromWire(const msg::Controller& c);

// A recent memory on the wire and in a file (the farm spools what robots send).
msg::RecentMemory ToWire(const memory::MemoryFile& m, uint64_t memory_id, uint64_t controller_version);
memory::MemoryFile FromWire(const msg::RecentMemory& m);

}  // namespace shoal::service
