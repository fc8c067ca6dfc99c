// Fast DDS 2.9 backend. Types come from fastddsgen (idl/shoal.idl) and are
// converted to and from the msg:: mapping by expanding wire.h's field lists.
// Type information is not sent, because Cyclone DDS 0.10 rejects endpoints
// that carry it and then nothing matches.
#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>
#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>
#include <fastdds/dds/topic/IContentFilter.hpp>
#include <fastdds/dds/topic/IContentFilterFactory.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <algorithm>
#include <condition_variable>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <stdexcept>
#include <stop_token>
#include <thread>
#include <type_traits>

#include "common/transport/transport.h"
#include "idl/fastdds/shoalPubSubTypes.h"

namespace shoal::transport {
namespace {

namespace dds = eprosima::fastdds::dds;
namespace gen = shoal::wire;

// ---- msg:: <-> generated conversions, one pair per type -------------------
#define TO_V(type, name) d.name() = static_cast<std::remove_reference_t<decltype(d.name())>>(s.name);
#define TO_S(name) d.name() = s.name;
#define TO_Q(elem, name) d.name() = s.name;
#define TO_N(elem, name)                                                  \
  d.name().resize(s.name.size());                                         \
  for (size_t i = 0; i < s.name.size(); ++i) ToGen(s.name[i], d.name()[i]);
#define FROM_V(type, name) d.name = static_cast<decltype(d.name)>(s.name());
#define FROM_S(name) d.name = s.name();
#define FROM_Q(elem, name) d.name = s.name();
#define FROM_N(elem, name)                                                \
  d.name.resize(s.name().size());                                         \
  for (size_t i = 0; i < s.name().size(); ++i) FromGen(s.name()[i], d.name[i]);
#define CONVERT(T)                                                                             \
  [[maybe_unused]] void ToGen(const msg::T& s, gen::T& d) { SHOAL_WIRE_##T(TO_V, TO_S, TO_Q, TO_N) } \
  [[maybe_unused]] void FromGen(const gen::T& s, msg::T& d) { SHOAL_WIRE_##T(FROM_V, FROM_S, FROM_Q, FROM_N) }
SHOAL_WIRE_NESTED_TYPES(CONVERT)
SHOAL_WIRE_TOPIC_TYPES(CONVERT)
#undef CONVERT

// ---- robot-id content filter ---------------------------------------------
// Fast DDS's DDS-SQL filter builds a DynamicData per sample and throws inside
// (measured: 60 % of the world's CPU at 20 robots). This one reads robot_id
// (or a batch's host_id), the first member of every robot-keyed type
// (wire_test checks), straight from
// the CDR payload. Registered in every participant, so that writers filter
// on their side and a robot process is sent only its own readings.
constexpr char kRobotFilterClass[] = "SHOAL_ROBOT_IDS";
constexpr uint32_t kSocketBufferBytes = 4u << 20;

class RobotIdFilter final : public dds::IContentFilter {
 public:
  explicit RobotIdFilter(RobotFilter f) : f_(std::move(f)) {}
  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo&, const GUID_t&) const override {
    if (payload.length < 8) return true;
    const uint8_t* d = payload.data;
    const bool little = (d[1] & 1) != 0;  // encapsulation 0x0001 = CDR little endian
    const uint32_t id = little ? uint32_t{d[4]} | uint32_t{d[5]} << 8 | uint32_t{d[6]} << 16 | uint32_t{d[7]} << 24
                               : uint32_t{d[7]} | uint32_t{d[6]} << 8 | uint32_t{d[5]} << 16 | uint32_t{d[4]} << 24;
    return f_.Accepts(id);
  }

 private:
  RobotFilter f_;
};

class RobotIdFilterFactory final : public dds::IContentFilterFactory {
 public:
  ReturnCode_t create_content_filter(const char*, const char*, const eprosima::fastdds::dds::TopicDataType*,
                                     const char* expression, const ParameterSeq&,
                                     dds::IContentFilter*& instance) override {
    if (expression == nullptr) return ReturnCode_t::RETCODE_OK;  // parameters only: keep the instance
    try {
      auto* f = new RobotIdFilter(RobotFilter::Parse(expression));
      delete static_cast<RobotIdFilter*>(instance);  // every instance is ours; the base has no virtual destructor
      instance = f;
      return ReturnCode_t::RETCODE_OK;
    } catch (const std::exception&) {
      return ReturnCode_t::RETCODE_BAD_PARAMETER;
    }
  }
  ReturnCode_t delete_content_filter(const char*, dds::IContentFilter* instance) override {
    delete static_cast<RobotIdFilter*>(instance);
    return ReturnCode_t::RETCODE_OK;
  }
};

RobotIdFilterFactory& FilterFactory() {
  static RobotIdFilterFactory* f = new RobotIdFilterFactory;  // outlives every participant
  return *f;
}

template <class T>
struct Gen;
#define GEN(T)                           \
  template <>                            \
  struct Gen<msg::T> {                   \
    using Type = gen::T;                 \
    using PubSub = gen::T##PubSubType;   \
  };
SHOAL_WIRE_TOPIC_TYPES(GEN)
#undef GEN

// ---- the participant and what its endpoints share -------------------------
struct Core {
  dds::DomainParticipant* participant = nullptr;
  dds::Publisher* publisher = nullptr;
  dds::Subscriber* subscriber = nullptr;
  std::mutex mu;
  std::map<std::string, dds::Topic*> topics;
  int filters = 0;
  std::string enclave;  // "robot-3 of /keys", when secure

  // Why the middleware may have refused an endpoint on `topic`.
  std::string Refusal(const char* topic) const {
    if (enclave.empty()) return "";
    return " (with DDS-Security: enclave " + enclave + " may not, by its permissions, or the governance has no rule for " +
           topic + ")";
  }

  ~Core() {
    if (participant == nullptr) return;
    participant->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant);
  }

  template <class T>
  dds::Topic* TopicFor(const char* name) {
    std::lock_guard lock(mu);
    if (auto it = topics.find(name); it != topics.end()) return it->second;
    const char* type_name = msg::TypeOf<T>::name;
    if (participant->find_type(type_name).empty()) {
      dds::TypeSupport type(new typename Gen<T>::PubSub());
      type->auto_fill_type_information(false);
      type->auto_fill_type_object(false);
      if (type.register_type(participant, type_name) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
        throw std::runtime_error(std::string("fastdds: cannot register type ") + type_name);
    }
    dds::Topic* topic = participant->create_topic(name, type_name, dds::TOPIC_QOS_DEFAULT);
    if (topic == nullptr) throw std::runtime_error(std::string("fastdds: cannot create topic ") + name);
    topics[name] = topic;
    return topic;
  }
};

template <class Q>
void ApplyQos(const Qos& qos, Q& q) {
  q.reliability().kind =
      qos.reliability == Reliability::kReliable ? dds::RELIABLE_RELIABILITY_QOS : dds::BEST_EFFORT_RELIABILITY_QOS;
  q.durability().kind = qos.durability == Durability::kTransientLocal ? dds::TRANSIENT_LOCAL_DURABILITY_QOS
                                                                      : dds::VOLATILE_DURABILITY_QOS;
  q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = qos.depth;
  // Fast DDS keeps only 10 instances (robots) per endpoint by default: the
  // 11th robot would never get its transient-local sample. No limit here;
  // keep-last bounds memory per robot.
  q.resource_limits().max_instances = 0;
  q.resource_limits().max_samples = 0;
  q.resource_limits().max_samples_per_instance = qos.depth;
}

template <class T>
class FastWriter final : public RawWriter {
 public:
  FastWriter(std::shared_ptr<Core> core, const char* topic, const Qos& qos) : core_(std::move(core)) {
    dds::DataWriterQos wq = core_->publisher->get_default_datawriter_qos();
    ApplyQos(qos, wq);
    // Writer-side filtering for up to this many filtered readers (robot processes).
    wq.writer_resource_limits().reader_filters_allocation = eprosima::fastrtps::ResourceLimitedContainerConfig(0, 256, 1);
    writer_ = core_->publisher->create_datawriter(core_->TopicFor<T>(topic), wq);
    if (writer_ == nullptr)
      throw std::runtime_error(std::string("fastdds: cannot create a writer on ") + topic + core_->Refusal(topic));
  }
  ~FastWriter() override { core_->publisher->delete_datawriter(writer_); }
  bool Write(const void* sample) override {
    std::lock_guard lock(mu_);
    ToGen(*static_cast<const T*>(sample), scratch_);
    return writer_->write(&scratch_);
  }
  int matched() const override {
    dds::PublicationMatchedStatus st;
    writer_->get_publication_matched_status(st);
    return st.current_count;
  }

 private:
  std::shared_ptr<Core> core_;
  dds::DataWriter* writer_ = nullptr;
  std::mutex mu_;
  typename Gen<T>::Type scratch_;
};

class Notifier final : public dds::DataReaderListener {
 public:
  explicit Notifier(std::shared_ptr<Signal> s) : signal_(std::move(s)) {}
  void on_data_available(dds::DataReader*) override { signal_->Notify(); }

 private:
  std::shared_ptr<Signal> signal_;
};

template <class T>
class FastReader final : public RawReader {
 public:
  FastReader(std::shared_ptr<Core> core, const char* topic, const Qos& qos, std::shared_ptr<Signal> signal,
             const RobotFilter* filter)
      : core_(std::move(core)) {
    dds::DataReaderQos rq = core_->subscriber->get_default_datareader_qos();
    ApplyQos(ForReader(qos), rq);
    if (signal) listener_ = std::make_unique<Notifier>(std::move(signal));
    dds::TopicDescription* description = core_->TopicFor<T>(topic);
    if constexpr (Routable<T>) {
      if (filter != nullptr) {
        std::lock_guard lock(core_->mu);
        const std::string name = std::string(topic) + "/filtered/" + std::to_string(core_->filters++);
        filtered_ = core_->participant->create_contentfilteredtopic(name, core_->topics.at(topic), filter->Text(), {},
                                                                    kRobotFilterClass);
        if (filtered_ == nullptr)
          throw std::runtime_error(std::string("fastdds: cannot filter ") + topic + " by robots " + filter->Text());
        description = filtered_;
      }
    }
    reader_ = core_->subscriber->create_datareader(description, rq, listener_.get(),
                                                   listener_ ? dds::StatusMask::data_available()
                                                             : dds::StatusMask::none());
    if (reader_ == nullptr)
      throw std::runtime_error(std::string("fastdds: cannot create a reader on ") + topic + core_->Refusal(topic));
  }
  ~FastReader() override {
    reader_->set_listener(nullptr);
    core_->subscriber->delete_datareader(reader_);
    if (filtered_ != nullptr) core_->participant->delete_contentfilteredtopic(filtered_);
  }
  size_t Take(size_t max, const std::function<void(const void*)>& sink) override {
    size_t n = 0;
    dds::SampleInfo info;
    while (n < max && reader_->take_next_sample(&scratch_, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      FromGen(scratch_, out_);
      sink(&out_);
      ++n;
    }
    return n;
  }
  int matched() const override {
    dds::SubscriptionMatchedStatus st;
    reader_->get_subscription_matched_status(st);
    return st.current_count;
  }

 private:
  std::shared_ptr<Core> core_;
  std::unique_ptr<Notifier> listener_;
  dds::ContentFilteredTopic* filtered_ = nullptr;
  dds::DataReader* reader_ = nullptr;
  typename Gen<T>::Type scratch_;
  T out_;
};

// ---- discovery server by name ---------------------------------------------
// Every IPv4 address the name has now, sorted; empty when it has none (a
// fleet's DNS drops a stopped container's name until it is back).
std::vector<std::string> ResolveIPv4(const std::string& host, std::string* error) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* res = nullptr;
  if (const int rc = getaddrinfo(host.c_str(), nullptr, &hints, &res); rc != 0) {
    if (error != nullptr) *error = gai_strerror(rc);
    return {};
  }
  std::vector<std::string> out;
  for (const addrinfo* a = res; a != nullptr; a = a->ai_next) {
    char text[INET_ADDRSTRLEN] = {};
    const auto* in = reinterpret_cast<const sockaddr_in*>(a->ai_addr);
    if (inet_ntop(AF_INET, &in->sin_addr, text, sizeof text) != nullptr) out.emplace_back(text);
  }
  freeaddrinfo(res);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::string Joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// The server's id is the last byte of its address (deploy/ starts
// fast-discovery-server so), which gives a server on a new address a new GUID
// prefix. Fast DDS 2.9 can add a server to a running client but not move one:
// it re-matches a known server at the locators that server announced before.
int ServerId(const std::string& address) {
  in_addr a{};
  inet_pton(AF_INET, address.c_str(), &a);
  return static_cast<int>(ntohl(a.s_addr) & 0xFF);
}

eprosima::fastdds::rtps::RemoteServerList_t Servers(const DiscoveryServer& ds,
                                                    const std::vector<std::string>& addresses) {
  eprosima::fastdds::rtps::RemoteServerList_t list;
  for (const auto& a : addresses) {
    eprosima::fastdds::rtps::RemoteServerAttributes server;
    eprosima::fastdds::rtps::get_server_client_default_guidPrefix(ServerId(a), server.guidPrefix);
    eprosima::fastrtps::rtps::Locator_t l;
    l.kind = LOCATOR_KIND_UDPv4;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(l, a);
    l.port = ds.port;
    server.metatrafficUnicastLocatorList.push_back(l);
    list.push_back(server);
  }
  return list;
}

// The builtin plugins, given the enclave's files (which LoadEnclave has
// already checked, since Fast DDS would not say what is wrong with them).
void AddSecurity(const security::Enclave& e, dds::DomainParticipantQos& pq) {
  auto& p = pq.properties().properties();
  const auto uri = [](const std::string& path) { return "file://" + path; };
  p.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", uri(e.identity_ca));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(e.identity_certificate));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", uri(e.private_key));
  p.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(e.permissions_ca));
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", uri(e.governance));
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", uri(e.permissions));
  p.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

class FastParticipant final : public Participant {
 public:
  explicit FastParticipant(const ParticipantOptions& o) : core_(std::make_shared<Core>()) {
    auto* factory = dds::DomainParticipantFactory::get_instance();
    // Profiles must be loaded before the default QoS is read, else they are
    // silently ignored; a bad profile file only logs, so check it here.
    if (const char* file = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE"); file != nullptr && *file != '\0') {
      if (!std::filesystem::exists(file))
        throw std::runtime_error(std::string("FASTRTPS_DEFAULT_PROFILES_FILE = ") + file + ": no such file");
      // load_profiles() reports success even when the automatic load of this
      // file failed to parse; loading it by name returns the parser's verdict.
      if (factory->load_XML_profiles_file(file) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
        throw std::runtime_error(std::string("FASTRTPS_DEFAULT_PROFILES_FILE = ") + file +
                                 ": not a valid Fast DDS profile file");
    }
    dds::DomainParticipantQos pq = factory->get_default_participant_qos();
    pq.name(o.name);
    if (o.discovery_server) {
      // A container's name appears in the fleet's DNS as it starts: give the
      // server's name a few seconds before calling it wrong.
      std::string error;
      const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(o.discovery_resolve_wait_ms);
      while (true) {
        server_addresses_ = ResolveIPv4(o.discovery_server->host, &error);
        if (!server_addresses_.empty() || std::chrono::steady_clock::now() >= until) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
      if (server_addresses_.empty())
        throw std::runtime_error("discovery server '" + o.discovery_server->host + "': cannot resolve it (" + error +
                                 ")");
      auto& dc = pq.wire_protocol().builtin.discovery_config;
      dc.discoveryProtocol = eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT;
      dc.m_DiscoveryServers = Servers(*o.discovery_server, server_addresses_);
      known_addresses_ = server_addresses_;
    }
    // The system's default socket buffers (208 KiB) overflowed when ten hosts
    // of a thousand robots started: 215 000 datagrams dropped in 50 s, and a
    // reliable stream waits for each lost one's repair. Unless a profile set
    // them; the kernel caps them at net.core.[rw]mem_max.
    if (pq.transport().listen_socket_buffer_size == 0) pq.transport().listen_socket_buffer_size = kSocketBufferBytes;
    if (pq.transport().send_socket_buffer_size == 0) pq.transport().send_socket_buffer_size = kSocketBufferBytes;
    if (o.fast_transport != FastTransport::kBuiltin) {
      pq.transport().use_builtin_transports = false;
      auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
      udp->receiveBufferSize = pq.transport().listen_socket_buffer_size;
      udp->sendBufferSize = pq.transport().send_socket_buffer_size;
      if (o.fast_transport == FastTransport::kUdp) {
        pq.transport().user_transports.push_back(udp);
      } else {
        // Discovery still needs UDP; user data goes over shared memory.
        pq.transport().user_transports.push_back(
            std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
        pq.transport().user_transports.push_back(udp);
      }
    }
    if (o.security) {
      AddSecurity(*o.security, pq);
      core_->enclave = o.security->name + " of " + o.security->keystore;
    }
    core_->participant = factory->create_participant(static_cast<dds::DomainId_t>(o.domain), pq);
    if (core_->participant == nullptr)
      throw std::runtime_error("fastdds: cannot create a participant on domain " + std::to_string(o.domain) +
                               (o.security ? " with enclave " + o.security->name + " of " + o.security->keystore +
                                                 " (the security plugins refused it; Fast DDS's lines above say why)"
                                           : std::string()));
    if (core_->participant->register_content_filter_factory(kRobotFilterClass, &FilterFactory()) !=
        eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
      throw std::runtime_error("fastdds: cannot register the robot-id content filter");
    core_->publisher = core_->participant->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    core_->subscriber = core_->participant->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    if (core_->publisher == nullptr || core_->subscriber == nullptr)
      throw std::runtime_error("fastdds: cannot create a publisher or subscriber");
    if (o.discovery_server)
      watcher_ = std::jthread([this, ds = *o.discovery_server, every = std::chrono::milliseconds(o.discovery_recheck_ms),
                               notice = o.notice](std::stop_token stop) { FollowServer(stop, ds, every, notice); });
  }
  Backend backend() const override { return Backend::kFastDds; }

 protected:
  std::unique_ptr<RawWriter> MakeWriter(msg::TypeId type, const char* topic, const Qos& qos) override {
    return DispatchType(type, [&]<class T>(T*) -> std::unique_ptr<RawWriter> {
      return std::make_unique<FastWriter<T>>(core_, topic, qos);
    });
  }
  std::unique_ptr<RawReader> MakeReader(msg::TypeId type, const char* topic, const Qos& qos,
                                        std::shared_ptr<Signal> signal, const RobotFilter* filter) override {
    return DispatchType(type, [&]<class T>(T*) -> std::unique_ptr<RawReader> {
      return std::make_unique<FastReader<T>>(core_, topic, qos, std::move(signal), filter);
    });
  }

 private:
  // Fast DDS keeps a discovery client's server list as it was given; a
  // server back on a new address is reached only once the list holds it.
  // Already matched endpoints talk directly and go on meanwhile. A lookup
  // cannot be interrupted: with the name gone and the resolver's upstream
  // unreachable, stopping waits out the resolver's timeout.
  void FollowServer(std::stop_token stop, const DiscoveryServer& ds, std::chrono::milliseconds every,
                    const std::function<void(const std::string&)>& notice) {
    const auto say = [&](const std::string& line) {
      if (notice) notice(line);
    };
    const std::string name = ds.host + ":" + std::to_string(ds.port);
    bool unresolved = false;
    std::mutex mu;
    std::condition_variable_any cv;
    while (!stop.stop_requested()) {
      {
        std::unique_lock lock(mu);
        cv.wait_for(lock, stop, every, [] { return false; });
      }
      if (stop.stop_requested()) return;
      std::string error;
      const auto now = ResolveIPv4(ds.host, &error);
      if (now.empty()) {
        if (!unresolved) say("discovery server " + name + ": cannot resolve it (" + error + "); keeping " +
                             Joined(server_addresses_));
        unresolved = true;
        continue;
      }
      unresolved = false;
      if (now == server_addresses_) continue;
      // Every address ever seen stays on the list: Fast DDS refuses to drop one.
      bool clash = false;
      for (const auto& a : now) {
        if (std::find(known_addresses_.begin(), known_addresses_.end(), a) != known_addresses_.end()) continue;
        for (const auto& k : known_addresses_)
          if (ServerId(k) == ServerId(a)) {
            say("discovery server " + name + " is now at " + a + ", whose id " + std::to_string(ServerId(a)) +
                " (its last byte) " + k + " had: Fast DDS cannot move a server, so peers that join from now on "
                "are not found (keep the servers' network a /24)");
            clash = true;
          }
        known_addresses_.push_back(a);
      }
      if (clash) {
        server_addresses_ = now;  // said once, not every second
        continue;
      }
      dds::DomainParticipantQos q;
      core_->participant->get_qos(q);
      q.wire_protocol().builtin.discovery_config.m_DiscoveryServers = Servers(ds, known_addresses_);
      if (const auto rc = core_->participant->set_qos(q); rc != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
        say("discovery server " + name + " is now at " + Joined(now) + " (was " + Joined(server_addresses_) +
            "): Fast DDS refused the new server list (set_qos returned " + std::to_string(rc()) +
            "); peers that join from now on are not found");
        server_addresses_ = now;  // said once; the next new address is tried afresh
        continue;
      }
      say("discovery server " + name + " is now at " + Joined(now) + " (was " + Joined(server_addresses_) +
          "); discovering through it");
      server_addresses_ = now;
    }
  }

  std::shared_ptr<Core> core_;
  std::vector<std::string> server_addresses_;  // the name's now; the watcher's own once it runs
  std::vector<std::string> known_addresses_;   // every address it has had, in order
  std::jthread watcher_;  // last: stopped before the participant goes
};

}  // namespace

std::unique_ptr<Participant> CreateFastDdsParticipant(const ParticipantOptions& options) {
  return std::make_unique<FastParticipant>(options);
}

}  // namespace shoal::transport
