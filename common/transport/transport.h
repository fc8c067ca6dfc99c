// The publish/subscribe interface every shoal process talks through. The only
// code that includes DDS headers lives behind it, in one backend per vendor:
//
//   fastdds     eProsima Fast DDS 2.9 (the default)
//   cyclonedds  Eclipse Cyclone DDS 0.10, over its C API
//   memory      a bus inside one process, for unit tests
//
// Fast DDS and Cyclone DDS participants interoperate on the wire: both are
// generated from idl/shoal.idl and register the same type and topic names.
//
// Entities are RAII objects. A Writer or Reader keeps what it needs of its
// participant alive, so the order in which they are destroyed does not matter.
// A Writer or Reader is used by one thread at a time; a Signal may be shared
// by several readers and waited on by one thread (a wait set).
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/security/keystore.h"
#include "common/transport/topics.h"
#include "common/transport/wire.h"

namespace shoal::transport {

enum class Backend { kFastDds, kCycloneDds, kInMemory };
const char* BackendName(Backend b);
// Throws std::invalid_argument "dds = X: expected fastdds, cyclonedds or memory".
Backend ParseBackend(std::string_view name);
// $SHOAL_DDS if set, else the build's default (CMake option SHOAL_DDS).
Backend DefaultBackend();
bool BackendAvailable(Backend b);

// Which Fast DDS transports a participant uses; other backends ignore it.
//  - kUdp (shoal's default): UDPv4 only. Fast DDS 2.9's shared-memory
//    transport can leave a restarted participant deaf after a process on the
//    same host was SIGKILLed (a reused port the dead owner still "holds"); the
//    restart tests caught it, and UDP on loopback measured no slower here.
//  - kShm: shared memory for user data, UDPv4 for discovery.
//  - kBuiltin: whatever Fast DDS enables by default (shared memory + UDPv4),
//    or what FASTRTPS_DEFAULT_PROFILES_FILE says.
enum class FastTransport { kUdp, kShm, kBuiltin };
// Throws std::invalid_argument naming the value and what was expected.
FastTransport ParseFastTransport(std::string_view name);

// A Fast DDS discovery server named by host, as a fleet's DNS gives it. Fast
// DDS itself (ROS_DISCOVERY_SERVER) resolves a name once, when the participant
// starts: a server that comes back on a new address is then never found again,
// and no newcomer meets the participants that were already running.
// Each address the name has is one server, whose id (fast-discovery-server
// -i) is the address's last byte: a server back on a new address is a new
// server to Fast DDS, which can add one to a running participant but not move
// one.
struct DiscoveryServer {
  std::string host;  // a name or a dotted IPv4 address
  uint16_t port = 11811;
};
// "HOST[:PORT]"; throws std::invalid_argument naming the value and what was expected.
DiscoveryServer ParseDiscoveryServer(std::string_view text);

struct ParticipantOptions {
  ParticipantOptions() = default;
  ParticipantOptions(Backend b, int d, std::string n) : backend(b), domain(d), name(std::move(n)) {}
  Backend backend = Backend::kFastDds;
  int domain = 0;
  std::string name = "shoal";
  FastTransport fast_transport = FastTransport::kUdp;
  // Set: the participant is a Fast DDS discovery client of this server (no
  // multicast discovery) and re-resolves its host every
  // `discovery_recheck_ms`; when the name has a new address it adds that
  // server and says so through `notice`. Fast DDS only.
  std::optional<DiscoveryServer> discovery_server;
  int discovery_recheck_ms = 1000;
  // How long a name unknown at start is waited for before the participant fails.
  int discovery_resolve_wait_ms = 5000;
  // Set: DDS-Security with this identity (common/security/README.md):
  // authentication, access control by the enclave's signed permissions, and
  // the governance's protection per topic. Fast DDS only.
  std::optional<security::Enclave> security;
  // Lines for the owner's log (from the middleware's side of things; may be
  // called on a thread of the transport's own).
  std::function<void(const std::string&)> notice;
};

// Set when data arrives at any reader it is attached to; WaitFor() sleeps
// until then (or a timeout) and clears it. Readers must be drained after a
// wake-up. A signal made with a handler instead calls it on the middleware's
// thread as data arrives, saving a thread wake-up per sample (the robot's
// sensor -> action path); the handler must not block.
class Signal {
 public:
  Signal() = default;
  explicit Signal(std::function<void()> handler) : handler_(std::move(handler)) {}
  void Notify() {
    if (handler_) {
      std::lock_guard lock(handler_mu_);  // one call at a time, whatever thread delivers
      try {
        handler_();
      } catch (...) {
        // The middleware's thread must not unwind (Cyclone's are C frames);
        // handlers report their own errors, this only keeps the process up.
      }
      return;
    }
    {
      std::lock_guard lock(mu_);
      pending_ = true;
    }
    cv_.notify_one();
  }
  bool has_handler() const { return static_cast<bool>(handler_); }
  // True if woken by data, false on timeout.
  bool WaitFor(std::chrono::nanoseconds timeout) {
    std::unique_lock lock(mu_);
    const bool woke = cv_.wait_for(lock, timeout, [&] { return pending_; });
    pending_ = false;
    return woke;
  }

 private:
  std::function<void()> handler_;
  std::mutex handler_mu_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool pending_ = false;
};

// Keeps a reader to the samples of some robots (the robot_id field). Robot
// processes read only their own sensor readings this way: Fast DDS filters on
// the writer's side (the samples are never sent), Cyclone DDS before they
// reach the reader's cache.
struct RobotFilter {
  std::vector<std::pair<uint32_t, uint32_t>> ranges;  // inclusive
  static RobotFilter Of(std::vector<uint32_t> ids);
  bool Accepts(uint32_t id) const {
    for (auto [lo, hi] : ranges)
      if (id >= lo && id <= hi) return true;
    return false;
  }
  std::string Text() const;  // "1-4,7"
  // Throws std::invalid_argument unless `text` is like Text()'s output.
  static RobotFilter Parse(std::string_view text);
};

template <class T>
concept HasRobotId = requires(const T& t) { t.robot_id; };
// What a RobotFilter reads of a sample: its robot id, or for a host's batch
// (SensorBatch, ActionBatch) the host's id, its lowest robot id. Either comes
// first in its struct. Works on a vendor's generated struct as on msg:: ones.
template <class T>
concept HasHostId = requires(const T& t) { t.host_id; };
template <class T>
concept Routable = HasRobotId<T> || HasHostId<T>;
template <Routable T>
uint32_t RoutingId(const T& t) {
  if constexpr (HasRobotId<T>)
    return t.robot_id;
  else
    return t.host_id;
}

// Type-erased endpoints; samples are the msg:: type the endpoint was made for.
class RawWriter {
 public:
  virtual ~RawWriter() = default;
  virtual bool Write(const void* sample) = 0;
  virtual int matched() const = 0;
};
class RawReader {
 public:
  virtual ~RawReader() = default;
  // Calls sink(sample) for up to `max` received samples, oldest first.
  virtual size_t Take(size_t max, const std::function<void(const void*)>& sink) = 0;
  virtual int matched() const = 0;
};

template <class T>
class Writer {
 public:
  Writer() = default;
  explicit Writer(std::unique_ptr<RawWriter> raw) : raw_(std::move(raw)) {}
  // False if the middleware refused the sample (it logs why).
  bool Write(const T& sample) { return raw_->Write(&sample); }
  // Readers currently matched (discovered, compatible QoS).
  int matched() const { return raw_->matched(); }
  explicit operator bool() const { return raw_ != nullptr; }

 private:
  std::unique_ptr<RawWriter> raw_;
};

template <class T>
class Reader {
 public:
  Reader() = default;
  explicit Reader(std::unique_ptr<RawReader> raw) : raw_(std::move(raw)) {}
  // Appends up to `max` samples to `out`; returns how many.
  size_t Take(std::vector<T>& out, size_t max = SIZE_MAX) {
    return raw_->Take(max, [&](const void* s) { out.push_back(*static_cast<const T*>(s)); });
  }
  // Calls f(const T&) for each taken sample, without copying.
  template <class F>
  size_t ForEach(F&& f, size_t max = SIZE_MAX) {
    return raw_->Take(max, [&](const void* s) { f(*static_cast<const T*>(s)); });
  }
  int matched() const { return raw_->matched(); }
  explicit operator bool() const { return raw_ != nullptr; }

 private:
  std::unique_ptr<RawReader> raw_;
};

class Participant {
 public:
  // Throws std::runtime_error with the middleware's reason if it cannot start.
  static std::unique_ptr<Participant> Create(const ParticipantOptions& options);
  virtual ~Participant() = default;

  template <class T>
  Writer<T> CreateWriter(const Topic<T>& topic) {
    return Writer<T>(MakeWriter(msg::TypeOf<T>::id, topic.name, topic.qos));
  }
  // `signal`, if given, is notified whenever data arrives; `filter`, if
  // given, keeps only the samples of those robots.
  template <class T>
  Reader<T> CreateReader(const Topic<T>& topic, std::shared_ptr<Signal> signal = nullptr,
                         const RobotFilter* filter = nullptr) {
    return Reader<T>(MakeReader(msg::TypeOf<T>::id, topic.name, topic.qos, std::move(signal), filter));
  }
  virtual Backend backend() const = 0;

 protected:
  // Throw std::runtime_error naming the topic when the middleware refuses.
  virtual std::unique_ptr<RawWriter> MakeWriter(msg::TypeId type, const char* topic, const Qos& qos) = 0;
  // `filter` may be null; types without a robot_id ignore it.
  virtual std::unique_ptr<RawReader> MakeReader(msg::TypeId type, const char* topic, const Qos& qos,
                                                std::shared_ptr<Signal> signal, const RobotFilter* filter) = 0;
};

// Calls f(static_cast<T*>(nullptr)) with the msg:: type named by `id`, so a
// backend can instantiate its templates from a run-time type id.
template <class F>
decltype(auto) DispatchType(msg::TypeId id, F&& f) {
  switch (id) {
#define SHOAL_DISPATCH(T) \
  case msg::TypeId::k##T: \
    return f(static_cast<msg::T*>(nullptr));
    SHOAL_WIRE_TOPIC_TYPES(SHOAL_DISPATCH)
#undef SHOAL_DISPATCH
  }
  return f(static_cast<msg::SensorReading*>(nullptr));  // unreachable: every id is listed
}

// Backend factories (each defined in its own file; absent ones throw).
std::unique_ptr<Participant> CreateFastDdsParticipant(const ParticipantOptions& options);
std::unique_ptr<Participant> CreateCycloneParticipant(const ParticipantOptions& options);
std::unique_ptr<Participant> CreateMemoryParticipant(const ParticipantOptions& options);

}  // namespace shoal::transport
