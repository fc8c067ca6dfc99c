// Recent memories (§5.2) on disk: Protobuf (idl/proto/shoal/memory.proto) in an
// envelope that lets a reader refuse a damaged file with a reason:
//
//   bytes 0-7   "SHOALMEM"
//   bytes 8-11  format version, little-endian (this build writes and reads 1)
//   bytes 12-19 payload length, little-endian
//   bytes 20-23 CRC-32 (IEEE) of the payload, little-endian
//   bytes 24-   the serialized MemoryRecord
//
// Loading checks the envelope, the checksum, then every value (finite numbers,
// actions in -1..1, columns of one length, ticks and times not going back).
// Saving is atomic: a failure leaves a previous file untouched.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/memory/recent_memory.h"

namespace shoal::memory {

inline constexpr uint32_t kMemoryFormatVersion = 1;

struct MemoryHeader {
  uint32_t robot = 0;
  std::string controller, scenario;
  uint64_t seed = 0;
  double dt = 0.02;
  std::string created_utc;
  std::string recorder;
};

struct MemoryFile {
  MemoryHeader header;
  std::vector<SensorActionPair> pairs;
};

// Every failure to read a memory: one line naming the file and the problem.
class MemoryFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The file's bytes; SaveMemory writes exactly these.
std::string EncodeMemory(const MemoryFile& m);
// `name` is used in error messages.
MemoryFile DecodeMemory(const std::string& bytes, const std::string& name);

void SaveMemory(const std::string& path, const MemoryFile& m);
MemoryFile LoadMemory(const std::string& path);

// The memories one after another as one (shoal memory merge): each later
// one starts two ticks (and 2 dt) after the previous one's last pair, so
// that the gap keeps every learner from joining across; the headers'
// controllers and scenarios are joined with " + ". `names` (one per file)
// are for messages. Throws std::invalid_argument for fewer than one file or
// a dt that differs from the first's.
MemoryFile MergeMemories(const std::vector<MemoryFile>& files, const std::vector<std::string>& names);

// One row per pair: tick,time,left,intensity,right,action,turn,speed[,x,y,heading].
std::string MemoryCsv(const MemoryFile& m);

uint32_t Crc32(const void* data, size_t size);

}  // namespace shoal::memory
