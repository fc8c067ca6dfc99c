// A bus inside one process with the semantics the services rely on: keep last
// N per key, and transient-local topics that hand a late reader the latest
// sample per key of every live writer. For unit tests of services' logic.
#include <algorithm>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>

#include "common/transport/transport.h"

namespace shoal::transport {
namespace {

struct TopicState {
  msg::TypeId type;
  std::vector<class MemReaderBase*> readers;
  int writers = 0;
  // Transient-local history: key -> (writer, sample).
  std::map<uint64_t, std::pair<const void*, std::shared_ptr<const void>>> retained;
};

struct Bus {
  std::mutex mu;
  std::map<std::pair<int, std::string>, TopicState> topics;

  TopicState& Get(int domain, const std::string& name, msg::TypeId type) {
    auto [it, inserted] = topics.try_emplace({domain, name}, TopicState{type, {}, 0, {}});
    if (!inserted && it->second.type != type)
      throw std::runtime_error("topic '" + name + "' already exists with another type");
    return it->second;
  }
};

Bus& TheBus() {
  static Bus* bus = new Bus;  // never destroyed: endpoints may outlive static teardown
  return *bus;
}

class MemReaderBase : public RawReader {
 public:
  // Bus lock held; returns the signal to notify once it is released.
  virtual Signal* Deliver(uint64_t key, const std::shared_ptr<const void>& sample) = 0;
};

template <class T>
class MemReader final : public MemReaderBase {
 public:
  MemReader(int domain, std::string topic, const Qos& qos, std::shared_ptr<Signal> signal, const RobotFilter* filter)
      : domain_(domain), topic_(std::move(topic)), qos_(ForReader(qos)), signal_(std::move(signal)) {
    if (filter != nullptr) filter_ = *filter;
    bool any = false;
    {
      Bus& bus = TheBus();
      std::lock_guard lock(bus.mu);
      TopicState& t = bus.Get(domain_, topic_, msg::TypeOf<T>::id);
      t.readers.push_back(this);
      if (qos_.durability == Durability::kTransientLocal)
        for (auto& [key, entry] : t.retained) any = Deliver(key, entry.second) != nullptr || any;
    }
    // A handler cannot run yet (its owner does not hold this reader yet); a
    // plain signal is set so the owner's first wait returns at once.
    if (any && !signal_->has_handler()) signal_->Notify();
  }
  ~MemReader() override {
    Bus& bus = TheBus();
    std::lock_guard lock(bus.mu);
    auto& readers = bus.topics.at({domain_, topic_}).readers;
    readers.erase(std::remove(readers.begin(), readers.end(), this), readers.end());
  }
  Signal* Deliver(uint64_t key, const std::shared_ptr<const void>& sample) override {
    if constexpr (Routable<T>) {
      if (filter_ && !filter_->Accepts(RoutingId(*static_cast<const T*>(sample.get())))) return nullptr;
    }
    const auto same_key = std::count_if(queue_.begin(), queue_.end(), [&](auto& e) { return e.first == key; });
    if (same_key >= qos_.depth) {
      auto oldest = std::find_if(queue_.begin(), queue_.end(), [&](auto& e) { return e.first == key; });
      queue_.erase(oldest);
    }
    queue_.emplace_back(key, *static_cast<const T*>(sample.get()));
    return signal_.get();
  }
  size_t Take(size_t max, const std::function<void(const void*)>& sink) override {
    std::deque<std::pair<uint64_t, T>> taken;
    {
      std::lock_guard lock(TheBus().mu);
      while (!queue_.empty() && taken.size() < max) {
        taken.push_back(std::move(queue_.front()));
        queue_.pop_front();
      }
    }
    for (auto& e : taken) sink(&e.second);
    return taken.size();
  }
  int matched() const override {
    std::lock_guard lock(TheBus().mu);
    return TheBus().topics.at({domain_, topic_}).writers;
  }

 private:
  int domain_;
  std::string topic_;
  Qos qos_;
  std::shared_ptr<Signal> signal_;
  std::optional<RobotFilter> filter_;
  std::deque<std::pair<uint64_t, T>> queue_;
};

template <class T>
class MemWriter final : public RawWriter {
 public:
  MemWriter(int domain, std::string topic, const Qos& qos) : domain_(domain), topic_(std::move(topic)), qos_(qos) {
    std::lock_guard lock(TheBus().mu);
    ++TheBus().Get(domain_, topic_, msg::TypeOf<T>::id).writers;
  }
  ~MemWriter() override {
    std::lock_guard lock(TheBus().mu);
    TopicState& t = TheBus().topics.at({domain_, topic_});
    --t.writers;
    std::erase_if(t.retained, [&](auto& e) { return e.second.first == this; });
  }
  bool Write(const void* sample) override {
    auto copy = std::make_shared<const T>(*static_cast<const T*>(sample));
    const uint64_t key = msg::KeyOf(*copy);
    std::vector<Signal*> notify;
    {
      std::lock_guard lock(TheBus().mu);
      TopicState& t = TheBus().topics.at({domain_, topic_});
      if (qos_.durability == Durability::kTransientLocal) t.retained[key] = {this, copy};
      for (MemReaderBase* r : t.readers)
        if (Signal* s = r->Deliver(key, copy)) notify.push_back(s);
    }
    // A reader destroyed meanwhile would leave a dangling signal; tests keep
    // readers alive while writers write.
    for (Signal* s : notify) s->Notify();
    return true;
  }
  int matched() const override {
    std::lock_guard lock(TheBus().mu);
    return static_cast<int>(TheBus().topics.at({domain_, topic_}).readers.size());
  }

 private:
  int domain_;
  std::string topic_;
  Qos qos_;
};

class MemParticipant final : public Participant {
 public:
  explicit MemParticipant(int domain) : domain_(domain) {}
  Backend backend() const override { return Backend::kInMemory; }

 protected:
  std::unique_ptr<RawWriter> MakeWriter(msg::TypeId type, const char* topic, const Qos& qos) override {
    return DispatchType(type, [&]<class T>(T*) -> std::unique_ptr<RawWriter> {
      return std::make_unique<MemWriter<T>>(domain_, topic, qos);
    });
  }
  std::unique_ptr<RawReader> MakeReader(msg::TypeId type, const char* topic, const Qos& qos,
                                        std::shared_ptr<Signal> signal, const RobotFilter* filter) override {
    return DispatchType(type, [&]<class T>(T*) -> std::unique_ptr<RawReader> {
      return std::make_unique<MemReader<T>>(domain_, topic, qos, std::move(signal), filter);
    });
  }

 private:
  int domain_;
};

}  // namespace

std::unique_ptr<Participant> CreateMemoryParticipant(const ParticipantOptions& options) {
  return std::make_unique<MemParticipant>(options.domain);
}

}  // namespace shoal::transport
