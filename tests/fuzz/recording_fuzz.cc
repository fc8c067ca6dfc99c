// Recordings (shoal record's files, common/record/recording.h) as replay and
// inspect read them: the header, then samples until the end or a cut. A
// refusal is a std::runtime_error from the header or a cut() line; every
// sample that reads is decoded as its topic's type, as replay does. Nothing
// may crash, leak, or allocate what a length merely claims.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <new>
#include <stdexcept>

#include "common/record/recording.h"
#include "common/record/samples.h"

using namespace shoal;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;  // fmemopen wants a buffer
  std::FILE* f = fmemopen(const_cast<uint8_t*>(data), size, "rb");
  if (f == nullptr) return 0;
  try {
    record::RecordingReader r(f, "fuzz.rec");
    record::Sample s;
    while (r.Next(&s)) {
      switch (r.topics()[s.topic].type) {
#define DECODE(T)                           \
  case msg::TypeId::k##T:                   \
    try {                                   \
      (void)record::Decode<msg::T>(s.payload); \
    } catch (const std::runtime_error&) {   \
    }                                       \
    break;
        SHOAL_WIRE_TOPIC_TYPES(DECODE)
#undef DECODE
      }
    }
  } catch (const std::runtime_error&) {
  }  // anything else, std::bad_alloc included, is a finding
  return 0;
}
