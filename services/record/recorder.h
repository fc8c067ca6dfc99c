// shoal record's participant: every sample of the chosen topics, as it
// arrives, into a recording (common/record). Samples are taken on the
// middleware's thread, since a lockstep world can outrun a polling recorder
// and best-effort readers keep only the last few per robot.
#pragma once

#include <cstdint>
#include <functional>
#include <stop_token>
#include <string>
#include <vector>

#include "common/transport/transport.h"

namespace shoal::record {

struct RecorderOptions {
  std::vector<std::string> topics;  // "sensor" or "shoal/sensor", or "all" (ResolveTopics)
  std::string out;                  // written as OUT.part, renamed when closed
  bool force = false;               // replace an existing recording
  std::string note;                 // free text kept in the header
  std::string recorder = "shoal record";
  uint32_t domain = 0;              // for the header: the participant's own domain
  double seconds = 0;               // stop after this long (0: when stopped)
  bool until_finished = false;      // stop a second after the world says it finished
  // Progress lines (the CLI's stderr).
  std::function<void(const std::string&)> say = [](const std::string&) {};
};

struct RecorderResult {
  uint64_t samples = 0;
  uint64_t bytes = 0;
  double seconds = 0;
};

// Records until `stop`, --seconds or the world's end; the file is whole and
// renamed into place when this returns. Throws std::invalid_argument for a
// topic it does not know, std::runtime_error if the file cannot be written:
// then nothing is at `out`, though OUT.part may be, readable up to its last
// sample.
RecorderResult RecordSession(const RecorderOptions& o, transport::Participant& dds, std::stop_token stop);

}  // namespace shoal::record
