#include "fleet/dds/profiles.hpp"

#include <cstdlib>

namespace fleet::dds {

const char* local_host_profile() { return FLEET_LOCAL_HOST_PROFILE; }

std::string use_profile_unless_set(const std::string& path) {
  const char* set = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE");
  if (set && *set) return set;
  setenv("FASTRTPS_DEFAULT_PROFILES_FILE", path.c_str(), 0);
  return path;
}

}  // namespace fleet::dds
