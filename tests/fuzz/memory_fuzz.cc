// Memory files (a header, Protobuf pairs and a CRC-32), as LoadMemory reads
// them: a refusal is a MemoryFileError; nothing may crash or allocate what
// the header merely claims.

#include <cstddef>
#include <cstdint>
#include <string>

#include "common/memory/memory_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const shoal::memory::MemoryFile m =
        shoal::memory::DecodeMemory(std::string(reinterpret_cast<const char*>(data), size), "fuzz.pb");
    // What loads must write back and load again.
    shoal::memory::DecodeMemory(shoal::memory::EncodeMemory(m), "fuzz-again.pb");
  } catch (const shoal::memory::MemoryFileError&) {
  }  // anything else, std::bad_alloc included, is a finding
  return 0;
}
