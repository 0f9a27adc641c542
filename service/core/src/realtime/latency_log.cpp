#include "fleet/realtime/latency_log.hpp"

#include <fstream>
#include <sstream>

namespace fleet {

bool write_latency_log(const std::string& path, const std::vector<LatencySample>& samples) {
  std::ofstream out(path);
  out.precision(9);
  for (const LatencySample& s : samples) out << s.latency << ' ' << s.state_wait << '\n';
  return static_cast<bool>(out);
}

void read_latency_log(const std::string& path, std::vector<LatencySample>& out) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    LatencySample s;
    if (!(fields >> s.latency)) break;
    if (!(fields >> s.state_wait)) s.state_wait = 0.0;
    out.push_back(s);
  }
}

}  // namespace fleet
