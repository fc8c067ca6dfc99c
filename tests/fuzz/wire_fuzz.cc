// Samples as they arrive from the wire, turned into what a service acts on:
// a Controller into a network (service::FromWire), a RecentMemory into a
// memory the farm spools. The bytes fill the sample field by field, in the
// order of its field list (common/transport/wire.h), so sequence lengths,
// sizes and enums disagree with each other as a hostile or broken writer's
// would. A refusal is an exception with a reason.
#include <google/protobuf/stubs/logging.h>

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

using namespace shoal;

namespace {

// Reads what is left of the input; zeros once it runs out.
class Bytes {
 public:
  Bytes(const uint8_t* d, size_t n) : d_(d), n_(n) {}
  template <class T>
  T Scalar() {
    T v{};
    if constexpr (std::is_same_v<T, bool>) {
      v = (Byte() & 1) != 0;
    } else {
      unsigned char raw[sizeof(T)] = {};
      for (auto& b : raw) b = Byte();
      std::memcpy(&v, raw, sizeof(T));
    }
    return v;
  }
  // Up to 4095 elements: longer sequences only slow the search down.
  size_t Count() { return (Byte() | (size_t{Byte()} << 8)) & 0x0FFF; }
  std::string Text() {
    const size_t n = Byte();
    std::string s;
    for (size_t i = 0; i < n && i < n_ - std::min(at_, n_); ++i) s += static_cast<char>(Byte());
    return s;
  }

 private:
  uint8_t Byte() { return at_ < n_ ? d_[at_++] : 0; }
  const uint8_t* d_;
  size_t n_, at_ = 0;
};

}  // namespace

// In msg's own namespace: the field lists name their enums unqualified.
namespace shoal::msg {
namespace {

#define FILL_V(type, name) s.name = in.Scalar<type>();
#define FILL_S(name) s.name = in.Text();
#define FILL_Q(elem, name) \
  s.name.resize(in.Count()); \
  for (auto& x : s.name) x = in.Scalar<elem>();
#define FILL_N(elem, name) \
  s.name.resize(in.Count()); \
  for (auto& x : s.name) Fill(in, x);
#define DEFINE_FILL(T) \
  [[maybe_unused]] void Fill(Bytes& in, msg::T& s) { SHOAL_WIRE_##T(FILL_V, FILL_S, FILL_Q, FILL_N) }
SHOAL_WIRE_NESTED_TYPES(DEFINE_FILL)
SHOAL_WIRE_TOPIC_TYPES(DEFINE_FILL)
#undef DEFINE_FILL

}  // namespace
}  // namespace shoal::msg

// Protobuf logs every refused message; at thousands of inputs a second that
// is most of the run's time and all of its log.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  google::protobuf::SetLogHandler(nullptr);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  Bytes in(data + 1, size - 1);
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
