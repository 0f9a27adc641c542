#include "fleet/runtime/allocator_setup.hpp"

#include <malloc.h>

#include <cstdlib>
#include <string>

namespace fleet {

void configure_allocator() {
  if (const char* v = std::getenv("FLEET_MALLOC"); v != nullptr && std::string(v) == "default") return;
  struct Setting {
    int param;
    const char* env;
    int value;
  };
  constexpr int kMiB = 1 << 20;
  const Setting settings[] = {{M_TOP_PAD, "MALLOC_TOP_PAD_", 16 * kMiB},
                              {M_TRIM_THRESHOLD, "MALLOC_TRIM_THRESHOLD_", 64 * kMiB},
                              {M_MMAP_THRESHOLD, "MALLOC_MMAP_THRESHOLD_", 32 * kMiB}};
  for (const Setting& s : settings)
    if (std::getenv(s.env) == nullptr) mallopt(s.param, s.value);
}

}  // namespace fleet
