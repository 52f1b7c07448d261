#include "bench/transport/iox_link.hpp"

#include <iceoryx_posh/popo/untyped_publisher.hpp>
#include <iceoryx_posh/popo/untyped_subscriber.hpp>
#include <iceoryx_posh/popo/wait_set.hpp>
#include <iceoryx_posh/runtime/posh_runtime.hpp>

#include "bench/transport/wire.hpp"

namespace rangesift::bench {
namespace {

iox::capro::ServiceDescription service(const std::string& topic) {
  return {"rangesift_bench", iox::capro::IdString_t(iox::cxx::TruncateToCapacity, topic.c_str()), "frame"};
}

class IoxInbox final : public Inbox {
 public:
  explicit IoxInbox(const std::string& topic) : subscriber_(service(topic), options()) {
    waitset_.attachState(subscriber_, iox::popo::SubscriberState::HAS_DATA).or_else([](auto) {
      throw std::runtime_error("iceoryx: cannot attach subscriber to a WaitSet");
    });
  }
  ~IoxInbox() override {
    release();
    waitset_.detachState(subscriber_, iox::popo::SubscriberState::HAS_DATA);
  }

  const std::byte* receive(Nanos timeout_ns) override {
    if (auto chunk = take()) return chunk;
    waitset_.timedWait(iox::units::Duration::fromNanoseconds(timeout_ns));
    return take();
  }
  void release() override {
    if (held_) subscriber_.release(held_);
    held_ = nullptr;
  }

 private:
  static iox::popo::SubscriberOptions options() {
    iox::popo::SubscriberOptions o;
    o.queueCapacity = 2;
    o.queueFullPolicy = iox::popo::QueueFullPolicy::DISCARD_OLDEST_DATA;
    return o;
  }
  const std::byte* take() {
    const std::byte* out = nullptr;
    subscriber_.take().and_then([&](const void* payload) {
      held_ = payload;
      out = static_cast<const std::byte*>(payload);
    });
    return out;
  }

  iox::popo::UntypedSubscriber subscriber_;
  iox::popo::WaitSet<1> waitset_;
  const void* held_ = nullptr;
};

class IoxOutbox final : public IoxPublisher {
 public:
  explicit IoxOutbox(const std::string& topic) : publisher_(service(topic)) {}
  ~IoxOutbox() override {
    if (loaned_) publisher_.release(loaned_);
  }
  std::byte* loan() override {
    publisher_.loan(static_cast<std::uint32_t>(kMessageBytes), 64).and_then([&](void* payload) { loaned_ = payload; });
    return static_cast<std::byte*>(loaned_);
  }
  std::uint32_t send() override {
    if (!loaned_) return 1;
    publisher_.publish(loaned_);
    loaned_ = nullptr;
    return 0;  // a too-slow subscriber loses its oldest chunk inside its own queue: counted end to end
  }
  [[nodiscard]] bool has_subscribers() const override { return publisher_.hasSubscribers(); }

 private:
  iox::popo::UntypedPublisher publisher_;
  void* loaned_ = nullptr;
};

}  // namespace

void iox_init_runtime(const std::string& name) {
  iox::runtime::PoshRuntime::initRuntime(iox::RuntimeName_t(iox::cxx::TruncateToCapacity, name.c_str()));
}

std::unique_ptr<Inbox> make_iox_inbox(const std::string& topic) { return std::make_unique<IoxInbox>(topic); }
std::unique_ptr<IoxPublisher> make_iox_outbox(const std::string& topic) { return std::make_unique<IoxOutbox>(topic); }

}  // namespace rangesift::bench
