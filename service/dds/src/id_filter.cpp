#include "fleet/dds/id_filter.hpp"

#include <unistd.h>

#include <cstring>

namespace fleet::dds {

namespace edds = eprosima::fastdds::dds;

std::string id_set_expression(const std::vector<std::string>& ids) {
  std::string e;
  for (const std::string& id : ids) e += std::to_string(id.size()) + ":" + id;
  return e;
}

std::optional<std::vector<std::string>> parse_id_set_expression(const std::string& e) {
  std::vector<std::string> ids;
  std::size_t at = 0;
  while (at < e.size()) {
    const std::size_t colon = e.find(':', at);
    if (colon == std::string::npos || colon == at || colon - at > 9) return std::nullopt;
    std::size_t n = 0;
    for (std::size_t k = at; k < colon; ++k) {
      if (e[k] < '0' || e[k] > '9') return std::nullopt;
      n = 10 * n + static_cast<std::size_t>(e[k] - '0');
    }
    if (colon + 1 + n > e.size()) return std::nullopt;
    ids.push_back(e.substr(colon + 1, n));
    at = colon + 1 + n;
  }
  return ids;
}

std::optional<std::string> agent_id_of(const eprosima::fastrtps::rtps::SerializedPayload_t& p) {
  // CDR encapsulation: 2 bytes representation id (0x0000 big, 0x0001 little
  // endian), 2 bytes options; then the first member, the key string: a 4-byte
  // length that counts the terminating NUL, the bytes, the NUL.
  if (p.data == nullptr || p.length < 9) return std::nullopt;
  const unsigned char* d = p.data;
  if (d[0] != 0 || d[1] > 1) return std::nullopt;
  const bool little = d[1] == 1;
  const std::uint32_t n = little ? (d[4] | d[5] << 8 | d[6] << 16 | static_cast<std::uint32_t>(d[7]) << 24)
                                 : (static_cast<std::uint32_t>(d[4]) << 24 | d[5] << 16 | d[6] << 8 | d[7]);
  if (n == 0 || n > p.length - 8 || d[8 + n - 1] != 0) return std::nullopt;
  return std::string(reinterpret_cast<const char*>(d + 8), n - 1);
}

bool IdGate::admit(const std::string& id) {
  if (id.empty() || id.size() > kMaxAgentIdLength) return false;
  std::lock_guard<std::mutex> lock(m_);
  if (ids_.count(id)) return true;
  if (ids_.size() >= capacity_) return false;
  ids_.insert(id);
  return true;
}

bool IdGate::admitted(const std::string& id) const {
  std::lock_guard<std::mutex> lock(m_);
  return ids_.count(id) > 0;
}

std::size_t IdGate::size() const {
  std::lock_guard<std::mutex> lock(m_);
  return ids_.size();
}

void IdGate::refuse(const std::string& id, Refusal why, const std::string& topic,
                    const eprosima::fastrtps::rtps::SerializedPayload_t& payload) {
  std::lock_guard<std::mutex> lock(m_);
  ++refused_samples_;
  if (pending_.size() >= kMaxPending || !pending_ids_.insert({id, topic}).second) return;
  pending_.push_back({id, why, topic, std::vector<unsigned char>(payload.data, payload.data + payload.length)});
}

std::vector<IdGate::Refused> IdGate::take_refused() {
  std::lock_guard<std::mutex> lock(m_);
  std::vector<Refused> out;
  out.swap(pending_);
  pending_ids_.clear();
  return out;
}

std::uint64_t IdGate::refused_samples() const {
  std::lock_guard<std::mutex> lock(m_);
  return refused_samples_;
}

namespace {

class IdSetFilter final : public edds::IContentFilter {
 public:
  explicit IdSetFilter(const std::vector<std::string>& ids) : ids_(ids.begin(), ids.end()) {}
  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo&, const GUID_t&) const override {
    const auto id = agent_id_of(payload);
    return id && ids_.count(*id) > 0;
  }

 private:
  std::unordered_set<std::string> ids_;
};

class GateFilter final : public edds::IContentFilter {
 public:
  GateFilter(IdGate* gate, GateMode mode, std::string topic) : gate_(gate), mode_(mode), topic_(std::move(topic)) {}
  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo&, const GUID_t&) const override {
    const auto id = agent_id_of(payload);
    if (!id) return false;
    if (mode_ == GateMode::AdmitNew ? gate_->admit(*id) : gate_->admitted(*id)) return true;
    using R = IdGate::Refusal;
    const bool valid = !id->empty() && id->size() <= kMaxAgentIdLength;
    gate_->refuse(*id, mode_ == GateMode::AdmittedOnly ? R::Unknown : valid ? R::Full : R::Invalid, topic_, payload);
    return false;
  }

 private:
  IdGate* gate_;
  GateMode mode_;
  std::string topic_;
};

}  // namespace

std::string IdFilterFactory::add_gate(IdGate* gate, GateMode mode, const std::string& topic) {
  std::lock_guard<std::mutex> lock(m_);
  // The pid makes the name unknown to every other process: no remote writer
  // can evaluate (and so bypass or misjudge) this process's gate.
  const std::string name = "FLEET_GATE_" + std::to_string(getpid()) + "_" + std::to_string(gates_.size());
  gates_.push_back({name, gate, mode, topic});
  return name;
}

IdFilterFactory::ReturnCode_t IdFilterFactory::create_content_filter(
    const char* filter_class_name, const char*, const edds::TopicDataType*, const char* filter_expression,
    const ParameterSeq&, edds::IContentFilter*& filter_instance) {
  if (std::strcmp(filter_class_name, kIdSetFilterClass) == 0) {
    if (filter_expression == nullptr)  // a parameter update: nothing of ours changes
      return filter_instance ? ReturnCode_t::RETCODE_OK : ReturnCode_t::RETCODE_BAD_PARAMETER;
    const auto ids = parse_id_set_expression(filter_expression);
    if (!ids) return ReturnCode_t::RETCODE_BAD_PARAMETER;
    delete static_cast<IdSetFilter*>(filter_instance);
    filter_instance = new IdSetFilter(*ids);
    return ReturnCode_t::RETCODE_OK;
  }
  std::lock_guard<std::mutex> lock(m_);
  for (const GateClass& g : gates_) {
    if (g.name != filter_class_name) continue;
    if (!filter_instance) filter_instance = new GateFilter(g.gate, g.mode, g.topic);
    return ReturnCode_t::RETCODE_OK;
  }
  return ReturnCode_t::RETCODE_BAD_PARAMETER;
}

IdFilterFactory::ReturnCode_t IdFilterFactory::delete_content_filter(const char* filter_class_name,
                                                                     edds::IContentFilter* filter_instance) {
  if (std::strcmp(filter_class_name, kIdSetFilterClass) == 0)
    delete static_cast<IdSetFilter*>(filter_instance);
  else
    delete static_cast<GateFilter*>(filter_instance);
  return ReturnCode_t::RETCODE_OK;
}

}  // namespace fleet::dds
