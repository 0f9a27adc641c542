#pragma once
// DDS Security for a fleet participant (docs/security.md): which credentials it
// presents and what it may publish where. Credentials come from
// deploy/security/make-fleet-pki.sh:
//   DIR/identity_ca.pem, DIR/permissions_ca.pem, DIR/governance.p7s,
//   DIR/identities/NAME/{cert.pem, key.pem, permissions.p7s}.
// Isolation per agent rests on DDS partitions, which the permissions grant: agent
// ID's info and state are written, and its commands read, in the partition
// "agent/ID" only; the daemon reads "agent/*" and writes each agent's commands in
// that agent's partition.
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include <string>
#include <vector>

namespace fleet::dds {

/// What a participant is in the fleet: it decides the partitions of its endpoints.
enum class Role {
  Daemon,    ///< reads every agent's partition, writes commands per agent
  Agents,    ///< an agent process or a swarm: its own agents' partitions only
  Operator,  ///< tools: goals and statuses in the default partition, reads states
};

struct Security {
  std::string dir;       ///< fleet credentials (make-fleet-pki.sh OUT); empty: DDS Security off
  std::string identity;  ///< NAME under DIR/identities: daemon, agent-ID, swarm-J, operator-NAME
  Role role = Role::Operator;
  std::vector<std::string> agents;  ///< Role::Agents: the agent ids it speaks for

  bool enabled() const { return !dir.empty(); }
};

/// The partition of agent `id`'s info, state and commands when secured.
std::string agent_partition(const std::string& id);
/// The daemon's and operators' view of every agent partition.
inline constexpr const char* kEveryAgentPartition = "agent/*";

/// Whether `id` can be secured: 1-64 characters of [A-Za-z0-9_.-] (it becomes a
/// certificate name and a partition name, where * ? [ ] are wildcards).
bool securable_id(const std::string& id);

/// Checks the credentials before any participant is created and throws
/// std::runtime_error naming the file and what is wrong: missing, unreadable, not
/// signed by the fleet's CA, expired or not yet valid (certificate and permissions),
/// the permissions granted to another subject, an id that cannot be secured.
void check_credentials(const Security& s);

/// Adds the PKI-DH authentication, permissions access control and AES-GCM crypto
/// plugins with these credentials to the participant QoS.
void apply_security(eprosima::fastdds::dds::DomainParticipantQos& qos, const Security& s);

/// The identity an agent process with id `agent_id` presents.
inline std::string agent_identity(const std::string& agent_id) { return "agent-" + agent_id; }

}  // namespace fleet::dds
