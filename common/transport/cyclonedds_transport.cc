// Cyclone DDS 0.10 backend over its C API (Debian ships no C++ binding).
// Types come from idlc (idl/shoal.idl); samples are converted to and from
// the msg:: mapping by expanding wire.h's field lists. Writes borrow the
// msg:: sample's strings and scalar sequences: dds_write serialises before it
// returns, so nothing is copied twice.
#include <dds/dds.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <type_traits>

#include "common/transport/transport.h"

extern "C" {
#include "idl/cyclonedds/shoal.h"
}

namespace shoal::transport {
namespace {

[[noreturn]] void Fail(const std::string& what, dds_return_t rc) {
  throw std::runtime_error("cyclonedds: " + what + ": " + dds_strretcode(rc));
}

// Buffers that must live until the write returns (nested struct sequences).
using Keep = std::vector<std::shared_ptr<void>>;

#define TO_V(type, name) d.name = static_cast<decltype(d.name)>(s.name);
#define TO_S(name) d.name = const_cast<char*>(s.name.c_str());
#define TO_Q(elem, name)                                                     \
  static_assert(std::is_same_v<std::remove_pointer_t<decltype(d.name._buffer)>, elem>); \
  d.name._maximum = d.name._length = static_cast<uint32_t>(s.name.size());  \
  d.name._buffer = const_cast<elem*>(s.name.data());                         \
  d.name._release = false;
#define TO_N(elem, name)                                                        \
  {                                                                             \
    using CElem = std::remove_pointer_t<decltype(d.name._buffer)>;              \
    auto buf = std::make_shared<std::vector<CElem>>(s.name.size());             \
    for (size_t i = 0; i < s.name.size(); ++i) ToC(s.name[i], (*buf)[i], keep); \
    d.name._maximum = d.name._length = static_cast<uint32_t>(s.name.size());    \
    d.name._buffer = buf->data();                                               \
    d.name._release = false;                                                    \
    keep.push_back(buf);                                                        \
  }
#define FROM_V(type, name) d.name = static_cast<decltype(d.name)>(s.name);
#define FROM_S(name) d.name = s.name != nullptr ? s.name : "";
#define FROM_Q(elem, name) d.name.assign(s.name._buffer, s.name._buffer + s.name._length);
#define FROM_N(elem, name)                                                   \
  d.name.resize(s.name._length);                                             \
  for (uint32_t i = 0; i < s.name._length; ++i) FromC(s.name._buffer[i], d.name[i]);
#define CONVERT(T)                                                                                      \
  [[maybe_unused]] void ToC(const msg::T& s, shoal_wire_##T& d, [[maybe_unused]] Keep& keep) {          \
    SHOAL_WIRE_##T(TO_V, TO_S, TO_Q, TO_N)                                                              \
  }                                                                                                     \
  [[maybe_unused]] void FromC(const shoal_wire_##T& s, msg::T& d) { SHOAL_WIRE_##T(FROM_V, FROM_S, FROM_Q, FROM_N) }
SHOAL_WIRE_NESTED_TYPES(CONVERT)
SHOAL_WIRE_TOPIC_TYPES(CONVERT)
#undef CONVERT

template <class T>
struct CType;
#define CTYPE(T)                                                        \
  template <>                                                           \
  struct CType<msg::T> {                                                \
    using Type = shoal_wire_##T;                                        \
    static const dds_topic_descriptor_t* desc() { return &shoal_wire_##T##_desc; } \
  };
SHOAL_WIRE_TOPIC_TYPES(CTYPE)
#undef CTYPE

struct Core {
  dds_entity_t participant = 0;
  std::mutex mu;
  std::map<std::string, dds_entity_t> topics;
  ~Core() {
    if (participant > 0) dds_delete(participant);
  }
  template <class T>
  dds_entity_t TopicFor(const char* name) {
    std::lock_guard lock(mu);
    if (auto it = topics.find(name); it != topics.end()) return it->second;
    const dds_entity_t t = dds_create_topic(participant, CType<T>::desc(), name, nullptr, nullptr);
    if (t < 0) Fail(std::string("create topic ") + name, t);
    topics[name] = t;
    return t;
  }
};

struct QosHolder {
  dds_qos_t* q;
  explicit QosHolder(const Qos& qos) : q(dds_create_qos()) {
    dds_qset_reliability(q, qos.reliability == Reliability::kReliable ? DDS_RELIABILITY_RELIABLE
                                                                       : DDS_RELIABILITY_BEST_EFFORT,
                         DDS_SECS(1));
    dds_qset_durability(q, qos.durability == Durability::kTransientLocal ? DDS_DURABILITY_TRANSIENT_LOCAL
                                                                          : DDS_DURABILITY_VOLATILE);
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, qos.depth);
  }
  ~QosHolder() { dds_delete_qos(q); }
  QosHolder(const QosHolder&) = delete;
  QosHolder& operator=(const QosHolder&) = delete;
};

template <class T>
class CycloneWriter final : public RawWriter {
 public:
  CycloneWriter(std::shared_ptr<Core> core, const char* topic, const Qos& qos) : core_(std::move(core)) {
    QosHolder q(qos);
    writer_ = dds_create_writer(core_->participant, core_->TopicFor<T>(topic), q.q, nullptr);
    if (writer_ < 0) Fail(std::string("create writer on ") + topic, writer_);
  }
  ~CycloneWriter() override { dds_delete(writer_); }
  bool Write(const void* sample) override {
    typename CType<T>::Type c{};
    Keep keep;
    ToC(*static_cast<const T*>(sample), c, keep);
    return dds_write(writer_, &c) == DDS_RETCODE_OK;
  }
  int matched() const override {
    dds_publication_matched_status_t st{};
    dds_get_publication_matched_status(writer_, &st);
    return static_cast<int>(st.current_count);
  }

 private:
  std::shared_ptr<Core> core_;
  dds_entity_t writer_ = 0;
};

void OnData(dds_entity_t, void* arg) { static_cast<Signal*>(arg)->Notify(); }

template <class T>
class CycloneReader final : public RawReader {
 public:
  CycloneReader(std::shared_ptr<Core> core, const char* topic, const Qos& qos, std::shared_ptr<Signal> signal,
                const RobotFilter* filter)
      : core_(std::move(core)), signal_(std::move(signal)) {
    QosHolder q(ForReader(qos));
    dds_entity_t t = core_->TopicFor<T>(topic);
    if constexpr (Routable<T>) {
      if (filter != nullptr) {
        // A topic entity of its own carries the filter (Cyclone filters per topic entity).
        filter_ = std::make_unique<RobotFilter>(*filter);
        own_topic_ = dds_create_topic(core_->participant, CType<T>::desc(), topic, nullptr, nullptr);
        if (own_topic_ < 0) Fail(std::string("create topic ") + topic, own_topic_);
        const dds_return_t rc = dds_set_topic_filter_and_arg(
            own_topic_,
            [](const void* sample, void* arg) {
              return static_cast<const RobotFilter*>(arg)->Accepts(
                  RoutingId(*static_cast<const typename CType<T>::Type*>(sample)));
            },
            filter_.get());
        if (rc != DDS_RETCODE_OK) Fail(std::string("filter ") + topic, rc);
        t = own_topic_;
      }
    }
    dds_listener_t* listener = nullptr;
    if (signal_) {
      listener = dds_create_listener(signal_.get());
      dds_lset_data_available(listener, OnData);
    }
    reader_ = dds_create_reader(core_->participant, t, q.q, listener);
    if (listener != nullptr) dds_delete_listener(listener);
    if (reader_ < 0) Fail(std::string("create reader on ") + topic, reader_);
  }
  ~CycloneReader() override {
    dds_delete(reader_);
    if (own_topic_ > 0) dds_delete(own_topic_);
  }
  size_t Take(size_t max, const std::function<void(const void*)>& sink) override {
    constexpr size_t kBatch = 64;
    size_t n = 0;
    while (n < max) {
      void* samples[kBatch] = {nullptr};
      dds_sample_info_t infos[kBatch];
      const size_t want = std::min(kBatch, max - n);
      const dds_return_t got = dds_take(reader_, samples, infos, want, static_cast<uint32_t>(want));
      if (got <= 0) break;
      for (dds_return_t i = 0; i < got; ++i) {
        if (!infos[i].valid_data) continue;
        FromC(*static_cast<const typename CType<T>::Type*>(samples[i]), out_);
        sink(&out_);
        ++n;
      }
      dds_return_loan(reader_, samples, got);
      if (static_cast<size_t>(got) < want) break;
    }
    return n;
  }
  int matched() const override {
    dds_subscription_matched_status_t st{};
    dds_get_subscription_matched_status(reader_, &st);
    return static_cast<int>(st.current_count);
  }

 private:
  std::shared_ptr<Core> core_;
  std::shared_ptr<Signal> signal_;  // the listener points at it
  std::unique_ptr<RobotFilter> filter_;  // the topic filter points at it
  dds_entity_t own_topic_ = 0;
  dds_entity_t reader_ = 0;
  T out_;
};

// DDS-Security through the participant's properties, as the specification
// names them. Debian installs the plugins outside the loader's path
// (SHOAL_CYCLONE_SECURITY_DIR, found at configure time; $SHOAL_CYCLONE_SECURITY_DIR
// overrides it), so they are loaded by full path.
dds_qos_t* SecurityQos(const security::Enclave& e) {
  const char* env = std::getenv("SHOAL_CYCLONE_SECURITY_DIR");
  const std::string dir = env != nullptr && *env != '\0' ? env : SHOAL_CYCLONE_SECURITY_DIR;
  if (dir.empty() || !std::filesystem::exists(std::filesystem::path(dir) / "libdds_security_auth.so"))
    throw std::invalid_argument("--security " + e.keystore + ": Cyclone DDS's security plugins " +
                                (dir.empty() ? std::string("were not found when shoal was built")
                                             : "are not in " + dir) +
                                " (libdds_security_auth.so; set $SHOAL_CYCLONE_SECURITY_DIR)");
  dds_qos_t* q = dds_create_qos();
  const auto plugin = [&](const char* kind, const char* file, const char* init, const char* fini) {
    const std::string k = std::string("dds.sec.") + kind + ".library.";
    dds_qset_prop(q, (k + "path").c_str(), (std::filesystem::path(dir) / file).c_str());
    dds_qset_prop(q, (k + "init").c_str(), init);
    dds_qset_prop(q, (k + "finalize").c_str(), fini);
  };
  plugin("auth", "libdds_security_auth.so", "init_authentication", "finalize_authentication");
  plugin("crypto", "libdds_security_crypto.so", "init_crypto", "finalize_crypto");
  plugin("access", "libdds_security_ac.so", "init_access_control", "finalize_access_control");
  const auto file = [&](const char* name, const std::string& path) { dds_qset_prop(q, name, ("file:" + path).c_str()); };
  file("dds.sec.auth.identity_ca", e.identity_ca);
  file("dds.sec.auth.identity_certificate", e.identity_certificate);
  file("dds.sec.auth.private_key", e.private_key);
  file("dds.sec.access.permissions_ca", e.permissions_ca);
  file("dds.sec.access.governance", e.governance);
  file("dds.sec.access.permissions", e.permissions);
  return q;
}

class CycloneParticipant final : public Participant {
 public:
  explicit CycloneParticipant(const ParticipantOptions& o) : core_(std::make_shared<Core>()) {
    dds_qos_t* qos = nullptr;
    if (o.security) qos = SecurityQos(*o.security);
    core_->participant = dds_create_participant(static_cast<dds_domainid_t>(o.domain), qos, nullptr);
    if (qos != nullptr) dds_delete_qos(qos);
    if (core_->participant < 0)
      Fail("create participant on domain " + std::to_string(o.domain) +
               (o.security ? " with enclave " + o.security->name + " of " + o.security->keystore +
                                 " (the security plugins refused it; Cyclone's log says why)"
                           : std::string()),
           core_->participant);
  }
  Backend backend() const override { return Backend::kCycloneDds; }

 protected:
  std::unique_ptr<RawWriter> MakeWriter(msg::TypeId type, const char* topic, const Qos& qos) override {
    return DispatchType(type, [&]<class T>(T*) -> std::unique_ptr<RawWriter> {
      return std::make_unique<CycloneWriter<T>>(core_, topic, qos);
    });
  }
  std::unique_ptr<RawReader> MakeReader(msg::TypeId type, const char* topic, const Qos& qos,
                                        std::shared_ptr<Signal> signal, const RobotFilter* filter) override {
    return DispatchType(type, [&]<class T>(T*) -> std::unique_ptr<RawReader> {
      return std::make_unique<CycloneReader<T>>(core_, topic, qos, std::move(signal), filter);
    });
  }

 private:
  std::shared_ptr<Core> core_;
};

}  // namespace

std::unique_ptr<Participant> CreateCycloneParticipant(const ParticipantOptions& options) {
  return std::make_unique<CycloneParticipant>(options);
}

}  // namespace shoal::transport
