// A learning farm worker's spool: the durable part of its state, in a folder
// of its own (no folder is shared between workers, which may run on
// different hosts).
//
//   DIR/memories/R-M.mem   robot R's memory M, the checksummed memory file
//                          format (common/memory/memory_file.h)
//   DIR/jobs/Q.job         learn request Q and its state (idl/proto/shoal/farm.proto, text)
//   DIR/networks/R-vV.pb   every controller robot R was pushed, by version:
//                          what a rollback re-issues
//   DIR/results/R-vV.txt   how version V did on robot R's probation, as the
//                          robot reported it (its own goal metric)
//
// Every file is written atomically, so a worker killed at any moment leaves
// each file whole or absent. A memory is spooled before its request is
// acknowledged: once a robot hears LEARN_QUEUED, what it sent survives any
// one worker.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/memory/memory_file.h"
#include "common/nn/network.h"

namespace shoal::farm {

struct Job {
  enum class State { kQueued, kDone, kFailed };
  uint64_t request_id = 0;
  uint32_t robot_id = 0;
  uint64_t memory_id = 0;
  std::string learner{}, parameters{};
  uint64_t seed = 0;
  uint64_t version = 0;          // the robot numbers its controllers: the result is this version
  uint64_t base_version = 0;
  uint64_t effective_tick = 0;
  uint64_t restore_version = 0;  // > 0: a rollback, re-issue that version's network as `version`
  State state = State::kQueued;
  std::string message{};
  std::string worker{};
  std::string received_utc{};
  bool operator==(const Job&) const = default;
};
const char* StateName(Job::State s);

// A robot's own result for one controller: its probation, kept or rolled back.
struct ProbationResult {
  uint32_t robot_id = 0;
  uint64_t version = 0, tick = 0;
  bool kept = false;
  double level = 0, baseline = 0;  // the mean goal metric on probation, and what it was compared with
  bool operator==(const ProbationResult&) const = default;
};

struct SpoolLimits {
  // A memory of more pairs is refused (3000 is a robot's minute; this is
  // over an hour at 50 Hz).
  uint64_t max_pairs = 200'000;
  // A spool file bigger than this is refused before it is read.
  uint64_t max_file_bytes = 64ull << 20;
};

class Spool {
 public:
  // Creates the folders. Throws std::runtime_error naming the folder.
  Spool(std::string dir, SpoolLimits limits = {});
  const std::string& dir() const { return dir_; }
  const SpoolLimits& limits() const { return limits_; }

  std::string MemoryPath(uint32_t robot, uint64_t memory_id) const;
  // Throws std::invalid_argument for more pairs than the limits allow and
  // std::runtime_error if the file cannot be written.
  void SaveMemory(uint32_t robot, uint64_t memory_id, const memory::MemoryFile& m);
  bool HasMemory(uint32_t robot, uint64_t memory_id) const;
  // Throws memory::MemoryFileError naming the file: missing, too big, corrupt.
  memory::MemoryFile LoadMemory(uint32_t robot, uint64_t memory_id) const;

  void SaveJob(const Job& job);
  std::optional<Job> LoadJob(uint64_t request_id) const;  // nullopt: none; throws for a bad file
  // Every job file; a file that does not parse is moved to DIR/jobs/bad/ and
  // its one-line reason appended to `errors`, so one bad file never stops a
  // worker from serving the rest.
  std::vector<Job> LoadJobs(std::vector<std::string>* errors) const;

  void SaveNetwork(uint32_t robot, uint64_t version, const nn::Network& net, const nn::Provenance& prov);
  bool HasNetwork(uint32_t robot, uint64_t version) const;
  // nullopt when this worker never saw that version; throws for a bad file.
  std::optional<std::pair<nn::Network, nn::Provenance>> LoadNetwork(uint32_t robot, uint64_t version) const;
  void SaveResult(const ProbationResult& r);
  bool HasResult(uint32_t robot, uint64_t version) const;
  // Robot `robot`'s results by version; a file that does not parse is named
  // in `errors` and skipped.
  std::vector<ProbationResult> LoadResults(uint32_t robot, std::vector<std::string>* errors) const;

 private:
  std::string dir_;
  SpoolLimits limits_;
};

}  // namespace shoal::farm
