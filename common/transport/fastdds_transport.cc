// Fast DDS 2.9 backend. Types come from fastddsgen (idl/shoal.idl) and are
// converted to and from the msg:: mapping by expanding wire.h's field lists.
// Type information is not sent, because Cyclone DDS 0.10 rejects endpoints
// that carry it and then nothing matches (FACTS.md).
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
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <stdexcept>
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
}

template <class T>
class FastWriter final : public RawWriter {
 public:
  FastWriter(std::shared_ptr<Core> core, const char* topic, const Qos& qos) : core_(std::move(core)) {
    dds::DataWriterQos wq = core_->publisher->get_default_datawriter_qos();
    ApplyQos(qos, wq);
    writer_ = core_->publisher->create_datawriter(core_->TopicFor<T>(topic), wq);
    if (writer_ == nullptr) throw std::runtime_error(std::string("fastdds: cannot create a writer on ") + topic);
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
  FastReader(std::shared_ptr<Core> core, const char* topic, const Qos& qos, std::shared_ptr<Signal> signal)
      : core_(std::move(core)) {
    dds::DataReaderQos rq = core_->subscriber->get_default_datareader_qos();
    ApplyQos(qos, rq);
    if (signal) listener_ = std::make_unique<Notifier>(std::move(signal));
    reader_ = core_->subscriber->create_datareader(core_->TopicFor<T>(topic), rq, listener_.get(),
                                                   listener_ ? dds::StatusMask::data_available()
                                                             : dds::StatusMask::none());
    if (reader_ == nullptr) throw std::runtime_error(std::string("fastdds: cannot create a reader on ") + topic);
  }
  ~FastReader() override {
    reader_->set_listener(nullptr);
    core_->subscriber->delete_datareader(reader_);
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
  dds::DataReader* reader_ = nullptr;
  typename Gen<T>::Type scratch_;
  T out_;
};

class FastParticipant final : public Participant {
 public:
  explicit FastParticipant(const ParticipantOptions& o) : core_(std::make_shared<Core>()) {
    auto* factory = dds::DomainParticipantFactory::get_instance();
    // Profiles must be loaded before the default QoS is read, else they are
    // silently ignored; a bad profile file only logs, so check it here.
    if (const char* file = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE"); file != nullptr && *file != '\0') {
      if (!std::filesystem::exists(file))
        throw std::runtime_error(std::string("FASTRTPS_DEFAULT_PROFILES_FILE = ") + file + ": no such file");
      if (factory->load_profiles() != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
        throw std::runtime_error(std::string("FASTRTPS_DEFAULT_PROFILES_FILE = ") + file +
                                 ": not a valid Fast DDS profile file");
    }
    dds::DomainParticipantQos pq = factory->get_default_participant_qos();
    pq.name(o.name);
    if (o.fast_transport != FastTransport::kDefault) {
      pq.transport().use_builtin_transports = false;
      if (o.fast_transport == FastTransport::kUdp) {
        pq.transport().user_transports.push_back(std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>());
      } else {
        // Discovery still needs UDP; user data goes over shared memory.
        pq.transport().user_transports.push_back(
            std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
        pq.transport().user_transports.push_back(std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>());
      }
    }
    core_->participant = factory->create_participant(static_cast<dds::DomainId_t>(o.domain), pq);
    if (core_->participant == nullptr)
      throw std::runtime_error("fastdds: cannot create a participant on domain " + std::to_string(o.domain));
    core_->publisher = core_->participant->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    core_->subscriber = core_->participant->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    if (core_->publisher == nullptr || core_->subscriber == nullptr)
      throw std::runtime_error("fastdds: cannot create a publisher or subscriber");
  }
  Backend backend() const override { return Backend::kFastDds; }

 protected:
  std::unique_ptr<RawWriter> MakeWriter(msg::TypeId type, const char* topic, const Qos& qos) override {
    return DispatchType(type, [&]<class T>(T*) -> std::unique_ptr<RawWriter> {
      return std::make_unique<FastWriter<T>>(core_, topic, qos);
    });
  }
  std::unique_ptr<RawReader> MakeReader(msg::TypeId type, const char* topic, const Qos& qos,
                                        std::shared_ptr<Signal> signal) override {
    return DispatchType(type, [&]<class T>(T*) -> std::unique_ptr<RawReader> {
      return std::make_unique<FastReader<T>>(core_, topic, qos, std::move(signal));
    });
  }

 private:
  std::shared_ptr<Core> core_;
};

}  // namespace

std::unique_ptr<Participant> CreateFastDdsParticipant(const ParticipantOptions& options) {
  return std::make_unique<FastParticipant>(options);
}

}  // namespace shoal::transport
