// Fast DDS's security log entries, as the daemon's watch reads them: what is a refused
// participant, what a refused endpoint, and what is neither (Fast DDS 2.9's wording).
#include "fleet/dds/security_log.hpp"

#include <gtest/gtest.h>

namespace fleet::dds {
namespace {

TEST(SecurityLog, RefusedParticipantsAndEndpointsAreToldFromOtherEntries) {
  EXPECT_EQ(classify_security_entry("SECURITY", "Error validating remote permissions for e8.23|0.0.1.c1 (Failed "
                                                "verification of the permissions file)."),
            SecurityRefusal::Participant);
  EXPECT_EQ(classify_security_entry("SECURITY", "Error checking remote participant  e8.23|0.0.1.c1 (domain)."),
            SecurityRefusal::Participant);
  EXPECT_EQ(classify_security_entry("SECURITY", "Error checking create remote writer 01.0f|0.0.3.2 (partition)"),
            SecurityRefusal::Endpoint);
  EXPECT_EQ(classify_security_entry("SECURITY", "Error checking create remote reader 01.0f|0.0.4.7 (topic)"),
            SecurityRefusal::Endpoint);
  // Other security errors and other categories pass on to the console.
  EXPECT_EQ(classify_security_entry("SECURITY", "Not shared secret for participant 01.0f|0.0.1.c1"),
            SecurityRefusal::None);
  EXPECT_EQ(classify_security_entry("RTPS_PDP", "Error validating remote permissions"), SecurityRefusal::None);
  EXPECT_EQ(security_refusals().participants, 0u) << "nothing counted before the watch is installed";
}

}  // namespace
}  // namespace fleet::dds
