// Workaround for a Fast DDS 2.9 abort with multicast peers (issue 13):
//   OutputTrafficManager.hpp:87: set_statistics_message_data: Assertion `it != collection_.end()'.
//
// Fast DDS 2.9's UDP locator selection (UDPTransportInterface::select_locators) prefers a
// multicast locator that two or more matched readers share (every Cyclone DDS participant
// with multicast announces 239.255.0.1:7401+250*domain as its default multicast locator) and
// then selects none of those readers' unicast locators. StatefulWriter::matched_reader_add
// opens output channels (OpenOutputChannel, which registers the locator in the transport's
// OutputTrafficManager) only for the selected locators, and then sends the new reader its
// first heartbeat / transient-local history through its own ReaderLocator, to its UNICAST
// locator. If nothing had opened that unicast locator before (e.g. a daemon reader matching
// one of that participant's writers), the send asserts. Upstream fixed it in Fast-DDS PR
// #5704 ("Fix assertion on OutputTrafficManager", 2025; 2.6.x/2.10.x/2.14.x/3.x), not in 2.9.
//
// This chaining transport wraps UDPv4 and selects every reader's unicast locators (multicast
// only for a reader that announces no unicast one), so every locator a writer sends to has
// had its output channel opened. Cost: data to several multicast-capable peers goes out once
// per peer by unicast instead of once by multicast.
#pragma once

#include <chrono>
#include <memory>
#include <utility>

#include <fastdds/rtps/common/LocatorSelector.hpp>
#include <fastdds/rtps/network/SenderResource.h>
#include <fastdds/rtps/transport/ChainingTransport.h>
#include <fastdds/rtps/transport/ChainingTransportDescriptor.h>
#include <fastdds/rtps/transport/TransportReceiverInterface.h>

namespace fleet::dds {

class UnicastFirstTransport : public eprosima::fastdds::rtps::ChainingTransport {
 public:
  explicit UnicastFirstTransport(const eprosima::fastdds::rtps::ChainingTransportDescriptor& d)
      : ChainingTransport(d) {}

  eprosima::fastdds::rtps::TransportDescriptorInterface* get_configuration() override {
    return low_level_transport_->get_configuration();
  }

  void select_locators(eprosima::fastrtps::rtps::LocatorSelector& selector) const override {
    auto& entries = selector.transport_starts();
    for (size_t i = 0; i < entries.size(); ++i) {
      eprosima::fastrtps::rtps::LocatorSelectorEntry* entry = entries[i];
      if (!entry->transport_should_process) continue;
      bool selected = false, has_unicast = false;
      for (size_t j = 0; j < entry->unicast.size(); ++j) {
        if (!IsLocatorSupported(entry->unicast[j])) continue;
        has_unicast = true;
        if (!selector.is_selected(entry->unicast[j])) {
          entry->state.unicast.push_back(j);
          selected = true;
        }
      }
      if (!has_unicast) {
        for (size_t j = 0; j < entry->multicast.size(); ++j) {
          if (IsLocatorSupported(entry->multicast[j])) {
            entry->state.multicast.push_back(j);
            selected = true;
            break;
          }
        }
      }
      if (selected) selector.select(i);
    }
  }

  bool send(eprosima::fastrtps::rtps::SenderResource* low, const eprosima::fastrtps::rtps::octet* buffer,
            uint32_t size, eprosima::fastrtps::rtps::LocatorsIterator* begin,
            eprosima::fastrtps::rtps::LocatorsIterator* end,
            const std::chrono::steady_clock::time_point& timeout) override {
    return low->send(buffer, size, begin, end, timeout);
  }

  void receive(eprosima::fastdds::rtps::TransportReceiverInterface* next, const eprosima::fastrtps::rtps::octet* buffer,
               uint32_t size, const eprosima::fastrtps::rtps::Locator_t& local,
               const eprosima::fastrtps::rtps::Locator_t& remote) override {
    next->OnDataReceived(buffer, size, local, remote);
  }
};

struct UnicastFirstTransportDescriptor : public eprosima::fastdds::rtps::ChainingTransportDescriptor {
  explicit UnicastFirstTransportDescriptor(std::shared_ptr<eprosima::fastdds::rtps::TransportDescriptorInterface> low)
      : ChainingTransportDescriptor(std::move(low)) {}
  eprosima::fastdds::rtps::TransportInterface* create_transport() const override {
    return new UnicastFirstTransport(*this);
  }
};

}  // namespace fleet::dds
