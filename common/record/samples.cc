#include "common/record/samples.h"

#include <google/protobuf/message.h>

#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <type_traits>

#include "idl/proto/shoal/samples.pb.h"

namespace shoal::record {

namespace pb = google::protobuf;
using FD = pb::FieldDescriptor;

namespace {

// The Protobuf C++ type a wire field is stored as.
template <class C>
constexpr FD::CppType StoredAs() {
  if constexpr (std::is_enum_v<C>) return FD::CPPTYPE_ENUM;
  else if constexpr (std::is_same_v<C, bool>) return FD::CPPTYPE_BOOL;
  else if constexpr (std::is_same_v<C, double>) return FD::CPPTYPE_DOUBLE;
  else if constexpr (std::is_same_v<C, uint64_t>) return FD::CPPTYPE_UINT64;
  else if constexpr (std::is_same_v<C, int64_t>) return FD::CPPTYPE_INT64;
  else if constexpr (std::is_unsigned_v<C>) return FD::CPPTYPE_UINT32;  // uint32, uint8
  else return FD::CPPTYPE_INT32;                                         // int32, int8
}

template <class C>
C Narrow(auto v, const FD* f) {
  if constexpr (std::is_enum_v<C> || std::is_same_v<C, bool> || std::is_same_v<C, double> ||
                sizeof(C) >= sizeof(v)) {
    return static_cast<C>(v);
  } else {
    if (v < static_cast<decltype(v)>(std::numeric_limits<C>::min()) ||
        v > static_cast<decltype(v)>(std::numeric_limits<C>::max()))
      throw std::runtime_error(f->full_name() + " = " + std::to_string(v) + ": out of range for the wire's " +
                               std::to_string(sizeof(C) * 8) + "-bit field");
    return static_cast<C>(v);
  }
}

template <class C>
void SetOne(pb::Message& m, const FD* f, const C& v) {
  const pb::Reflection* r = m.GetReflection();
  if constexpr (std::is_enum_v<C>) r->SetEnumValue(&m, f, static_cast<int>(v));
  else if constexpr (std::is_same_v<C, bool>) r->SetBool(&m, f, v);
  else if constexpr (std::is_same_v<C, double>) r->SetDouble(&m, f, v);
  else if constexpr (std::is_same_v<C, uint64_t>) r->SetUInt64(&m, f, v);
  else if constexpr (std::is_same_v<C, int64_t>) r->SetInt64(&m, f, v);
  else if constexpr (std::is_unsigned_v<C>) r->SetUInt32(&m, f, v);
  else r->SetInt32(&m, f, v);
}

template <class C>
void AddOne(pb::Message& m, const FD* f, const C& v) {
  const pb::Reflection* r = m.GetReflection();
  if constexpr (std::is_same_v<C, double>) r->AddDouble(&m, f, v);
  else if constexpr (std::is_same_v<C, uint64_t>) r->AddUInt64(&m, f, v);
  else if constexpr (std::is_same_v<C, int64_t>) r->AddInt64(&m, f, v);
  else if constexpr (std::is_unsigned_v<C>) r->AddUInt32(&m, f, v);
  else r->AddInt32(&m, f, v);
}

template <class C>
C GetOne(const pb::Message& m, const FD* f) {
  const pb::Reflection* r = m.GetReflection();
  if constexpr (std::is_enum_v<C>) return static_cast<C>(static_cast<uint32_t>(r->GetEnumValue(m, f)));
  else if constexpr (std::is_same_v<C, bool>) return r->GetBool(m, f);
  else if constexpr (std::is_same_v<C, double>) return r->GetDouble(m, f);
  else if constexpr (std::is_same_v<C, uint64_t>) return r->GetUInt64(m, f);
  else if constexpr (std::is_same_v<C, int64_t>) return r->GetInt64(m, f);
  else if constexpr (std::is_unsigned_v<C>) return Narrow<C>(r->GetUInt32(m, f), f);
  else return Narrow<C>(r->GetInt32(m, f), f);
}

template <class C>
C GetAt(const pb::Message& m, const FD* f, int i) {
  const pb::Reflection* r = m.GetReflection();
  if constexpr (std::is_same_v<C, double>) return r->GetRepeatedDouble(m, f, i);
  else if constexpr (std::is_same_v<C, uint64_t>) return r->GetRepeatedUInt64(m, f, i);
  else if constexpr (std::is_same_v<C, int64_t>) return r->GetRepeatedInt64(m, f, i);
  else if constexpr (std::is_unsigned_v<C>) return Narrow<C>(r->GetRepeatedUInt32(m, f, i), f);
  else return Narrow<C>(r->GetRepeatedInt32(m, f, i), f);
}

const pb::Descriptor* Find(const char* name) {
  const pb::Descriptor* d = shoal::samples::SensorReading::descriptor()->file()->FindMessageTypeByName(name);
  if (d == nullptr) throw std::logic_error(std::string("samples.proto has no message ") + name);
  return d;
}

}  // namespace

// Each conversion and the schema check below is one expansion of a type's
// field list (wire.h). In msg's namespace: the lists name their enums unqualified.
}  // namespace shoal::record

namespace shoal::msg {
namespace {
using record::pb::Message;
using FD = google::protobuf::FieldDescriptor;

#define PUT_V(type, name) record::SetOne<type>(m, d->field(i++), s.name);
#define PUT_S(name) m.GetReflection()->SetString(&m, d->field(i++), s.name);
#define PUT_Q(elem, name)                              \
  {                                                    \
    const FD* f = d->field(i++);                       \
    for (const elem& x : s.name) record::AddOne<elem>(m, f, x); \
  }
#define PUT_N(elem, name)                                                 \
  {                                                                       \
    const FD* f = d->field(i++);                                          \
    for (const elem& x : s.name) Put(x, *m.GetReflection()->AddMessage(&m, f)); \
  }
#define GET_V(type, name) s.name = record::GetOne<type>(m, d->field(i++));
#define GET_S(name) s.name = m.GetReflection()->GetString(m, d->field(i++));
#define GET_Q(elem, name)                                                    \
  {                                                                          \
    const FD* f = d->field(i++);                                             \
    const int n = m.GetReflection()->FieldSize(m, f);                        \
    s.name.resize(static_cast<size_t>(n));                                   \
    for (int k = 0; k < n; ++k) s.name[static_cast<size_t>(k)] = record::GetAt<elem>(m, f, k); \
  }
#define GET_N(elem, name)                                                                \
  {                                                                                      \
    const FD* f = d->field(i++);                                                         \
    const int n = m.GetReflection()->FieldSize(m, f);                                    \
    s.name.resize(static_cast<size_t>(n));                                               \
    for (int k = 0; k < n; ++k)                                                          \
      Get(m.GetReflection()->GetRepeatedMessage(m, f, k), s.name[static_cast<size_t>(k)]); \
  }
#define CONVERT(T)                                                                   \
  [[maybe_unused]] void Put(const T& s, Message& m) {                                \
    const auto* d = m.GetDescriptor();                                               \
    int i = 0;                                                                       \
    SHOAL_WIRE_##T(PUT_V, PUT_S, PUT_Q, PUT_N)                                       \
  }                                                                                  \
  [[maybe_unused]] void Get(const Message& m, T& s) {                                \
    const auto* d = m.GetDescriptor();                                               \
    int i = 0;                                                                       \
    SHOAL_WIRE_##T(GET_V, GET_S, GET_Q, GET_N)                                       \
  }
SHOAL_WIRE_NESTED_TYPES(CONVERT)
SHOAL_WIRE_TOPIC_TYPES(CONVERT)
#undef CONVERT

// One expected field: its name, how it is stored, whether repeated, and the
// nested message's name for N entries.
struct Expected {
  const char* name;
  FD::CppType type;
  bool repeated;
  const char* nested;
};
#define EXP_V(type, name) {#name, record::StoredAs<type>(), false, nullptr},
#define EXP_S(name) {#name, FD::CPPTYPE_STRING, false, nullptr},
#define EXP_Q(elem, name) {#name, record::StoredAs<elem>(), true, nullptr},
#define EXP_N(elem, name) {#name, FD::CPPTYPE_MESSAGE, true, #elem},
#define LIST(T) {#T, {SHOAL_WIRE_##T(EXP_V, EXP_S, EXP_Q, EXP_N)}},
const std::vector<std::pair<const char*, std::vector<Expected>>>& FieldLists() {
  static const std::vector<std::pair<const char*, std::vector<Expected>>> lists = {
      SHOAL_WIRE_NESTED_TYPES(LIST) SHOAL_WIRE_TOPIC_TYPES(LIST)};
  return lists;
}
#undef LIST

}  // namespace
}  // namespace shoal::msg

namespace shoal::record {

std::vector<std::string> CheckSchema() {
  std::vector<std::string> bad;
  const pb::FileDescriptor* file = shoal::samples::SensorReading::descriptor()->file();
  for (const auto& [type, fields] : msg::FieldLists()) {
    const pb::Descriptor* d = file->FindMessageTypeByName(type);
    if (d == nullptr) {
      bad.push_back(std::string("samples.proto has no message ") + type);
      continue;
    }
    if (static_cast<size_t>(d->field_count()) != fields.size())
      bad.push_back(std::string(type) + ": the wire has " + std::to_string(fields.size()) + " fields, samples.proto " +
                    std::to_string(d->field_count()));
    for (size_t i = 0; i < fields.size() && i < static_cast<size_t>(d->field_count()); ++i) {
      const FD* f = d->field(static_cast<int>(i));
      const auto& e = fields[i];
      const bool nested_ok = e.nested == nullptr || (f->message_type() && f->message_type()->name() == e.nested);
      if (f->name() != e.name || f->cpp_type() != e.type || f->is_repeated() != e.repeated || !nested_ok)
        bad.push_back(std::string(type) + " field " + std::to_string(i + 1) + ": the wire has " + e.name + " (" +
                      FD::CppTypeName(e.type) + (e.repeated ? ", repeated" : "") + "), samples.proto has " +
                      f->name() + " (" + f->cpp_type_name() + (f->is_repeated() ? ", repeated" : "") + ")");
    }
  }
  return bad;
}

namespace {
// The conversions index fields by position: a schema that disagrees would
// make reflection abort, so it is checked once, before the first use.
void EnsureSchema() {
  static const std::vector<std::string> bad = CheckSchema();
  if (!bad.empty()) throw std::logic_error("samples.proto disagrees with the wire: " + bad.front());
}
pb::Message* NewMessage(msg::TypeId id) {
  return pb::MessageFactory::generated_factory()->GetPrototype(DescriptorOf(id))->New();
}
}  // namespace

const pb::Descriptor* DescriptorOf(msg::TypeId id) { return Find(TypeName(id)); }

const char* TypeName(msg::TypeId id) {
  switch (id) {
#define NAME(T) \
  case msg::TypeId::k##T: return #T;
    SHOAL_WIRE_TOPIC_TYPES(NAME)
#undef NAME
  }
  return "?";
}

msg::TypeId TypeNamed(std::string_view full_name) {
#define MATCH(T) \
  if (full_name == "shoal.samples." #T) return msg::TypeId::k##T;
  SHOAL_WIRE_TOPIC_TYPES(MATCH)
#undef MATCH
  throw std::invalid_argument("type " + std::string(full_name) + ": expected a shoal.samples topic type");
}

template <class T>
std::string Encode(const T& sample) {
  EnsureSchema();
  std::unique_ptr<pb::Message> m(NewMessage(msg::TypeOf<T>::id));
  msg::Put(sample, *m);
  std::string out;
  m->SerializeToString(&out);
  return out;
}

template <class T>
T Decode(std::string_view bytes) {
  EnsureSchema();
  std::unique_ptr<pb::Message> m(NewMessage(msg::TypeOf<T>::id));
  if (!m->ParseFromArray(bytes.data(), static_cast<int>(bytes.size())))
    throw std::runtime_error(std::string(TypeName(msg::TypeOf<T>::id)) + ": " + std::to_string(bytes.size()) +
                             " bytes that do not parse as " + m->GetDescriptor()->full_name());
  T s;
  msg::Get(*m, s);
  return s;
}

#define INSTANTIATE(T)                           \
  template std::string Encode(const msg::T&); \
  template msg::T Decode(std::string_view);
SHOAL_WIRE_TOPIC_TYPES(INSTANTIATE)
#undef INSTANTIATE

}  // namespace shoal::record
