// Wire samples filled field by field from a fuzzer's bytes, in the order of
// their field lists (common/transport/wire.h), so sequence lengths, sizes and
// enums disagree with each other as a hostile or broken writer's would.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>

#include "common/transport/wire.h"

namespace shoal::fuzz {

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
    const size_t want = Byte();  // before `at_` is read below: argument order is unspecified
    const size_t n = std::min(want, n_ - std::min(at_, n_));
    std::string s;
    for (size_t i = 0; i < n; ++i) s += static_cast<char>(Byte());
    return s;
  }
  uint8_t Byte() { return at_ < n_ ? d_[at_++] : 0; }
  bool empty() const { return at_ >= n_; }

 private:
  const uint8_t* d_;
  size_t n_, at_ = 0;
};

}  // namespace shoal::fuzz

// In msg's own namespace: the field lists name their enums unqualified.
namespace shoal::msg {

#define SHOAL_FUZZ_FILL_V(type, name) s.name = in.template Scalar<type>();
#define SHOAL_FUZZ_FILL_S(name) s.name = in.Text();
#define SHOAL_FUZZ_FILL_Q(elem, name) \
  s.name.resize(in.Count());          \
  for (auto& x : s.name) x = in.template Scalar<elem>();
#define SHOAL_FUZZ_FILL_N(elem, name) \
  s.name.resize(in.Count());          \
  for (auto& x : s.name) Fill(in, x);
// `In` is fuzz::Bytes, or any source with the same Scalar<T>(), Count() and
// Text() (record_test fills samples from a seeded stream).
#define SHOAL_FUZZ_DEFINE_FILL(T)                                                                  \
  template <class In>                                                                              \
  void Fill(In& in, msg::T& s) {                                                                   \
    SHOAL_WIRE_##T(SHOAL_FUZZ_FILL_V, SHOAL_FUZZ_FILL_S, SHOAL_FUZZ_FILL_Q, SHOAL_FUZZ_FILL_N)     \
  }
SHOAL_WIRE_NESTED_TYPES(SHOAL_FUZZ_DEFINE_FILL)
SHOAL_WIRE_TOPIC_TYPES(SHOAL_FUZZ_DEFINE_FILL)
#undef SHOAL_FUZZ_DEFINE_FILL

}  // namespace shoal::msg
