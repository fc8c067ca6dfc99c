// Samples as they arrive from the wire, turned into what a service acts on:
// a Controller into a network (service::FromWire), a RecentMemory into a
// memory the farm spools. The bytes fill the sample field by field, in the
// order of its field list (common/transport/wire.h), so sequence lengths,
// sizes and enums disagree with each other as a hostile or broken writer's
// would. A refusal is an exception with a reason.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <new>
#include <string>
#include <type_traits>
#include <vector>

#include "common/transport/wire.h"
#include "services/common/service.h"
#include "tests/fuzz/fill.h"

using namespace shoal;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  fuzz::Bytes in(data + 1, size - 1);
  try {
    if (data[0] % 2 == 0) {
      msg::Controller c;
      msg::Fill(in, c);
      const nn::Network net = service::FromWire(c);
      std::vector<double> x(net.shape().inputs, 0.5), y(net.shape().outputs);
      net.Forward(x, y);
    } else {
      msg::RecentMemory m;
      msg::Fill(in, m);
      const memory::MemoryFile f = service::FromWire(m);
      memory::DecodeMemory(memory::EncodeMemory(f), "wire");  // what the farm spools must load again
    }
  } catch (const std::bad_alloc&) {
    throw;  // asking for what the input merely claims is a finding, not a refusal
  } catch (const std::exception& e) {
    if (std::getenv("SHOAL_FUZZ_VERBOSE") != nullptr) std::fprintf(stderr, "refused: %s\n", e.what());
  }
  return 0;
}
