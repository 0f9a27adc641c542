#pragma once
// Which Fast DDS XML profile a process runs with. Fast DDS 2.9 reads the file
// named by FASTRTPS_DEFAULT_PROFILES_FILE when the first participant is created;
// without one its built-in default sends multicast discovery out of every
// interface. Tests, the demo and the benchmarks keep to this host instead.
#include <string>

namespace fleet::dds {

/// Absolute path of deploy/fastdds/local_host.xml in the source tree this was
/// built from: UDPv4 on 127.0.0.1 only.
const char* local_host_profile();

/// Sets FASTRTPS_DEFAULT_PROFILES_FILE to `path` unless the user has already set
/// it (a user's choice wins). Call before the first participant is created; child
/// processes inherit it. Returns the profile file now in effect.
std::string use_profile_unless_set(const std::string& path);

}  // namespace fleet::dds
