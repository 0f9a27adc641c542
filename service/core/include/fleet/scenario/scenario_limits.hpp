#pragma once
// The documented limits on a scenario (docs/scenario-format.md, "Limits"). Every
// stage after parsing sizes something from these values: the wall index has one
// cell per square metre of the walls' extent, the simulator records one sample
// per agent and tick, the agents' ids become DDS keys, process arguments and file
// names. A scenario within them can be run; one outside is refused while parsing
// or validating, with the field named.
#include <cstddef>
#include <string>

namespace fleet::limits {

/// Files above this are refused before parsing: yaml-cpp takes about 50 bytes of
/// memory per byte of text (a 17 MB file of 100k agents takes 0.9 GB), and a
/// generated scenario of kMaxAgents agents is about 20 MB.
inline constexpr std::size_t kMaxFileBytes = 32u << 20;
/// Agents per scenario; also the DDS tools' largest --capacity (dds::kMaxCapacity).
inline constexpr std::size_t kMaxAgents = 100000;
/// Walls per scenario, and vertices per polygon (the simplicity check is quadratic in them).
inline constexpr std::size_t kMaxWalls = 100000;
inline constexpr std::size_t kMaxPolygonVertices = 256;
/// Vertices of all walls together (YAML aliases could repeat one large polygon).
inline constexpr std::size_t kMaxTotalVertices = 1000000;

/// |x| and |y| of every point, metres: keeps sums and differences of coordinates exact enough.
inline constexpr double kMaxCoordinate = 1e6;
/// The box around world.bounds and every wall: at most this on each side, m ...
inline constexpr double kMaxWorldSide = 10000.0;
/// ... and this in area, m^2 (the wall index holds one cell per square metre).
inline constexpr double kMaxWorldArea = 1e6;

inline constexpr double kMaxRadius = 50.0;      ///< m
inline constexpr double kMaxSpeed = 100.0;      ///< m/s
inline constexpr double kMaxAccel = 100.0;      ///< m/s^2
inline constexpr double kMinDt = 1e-4;          ///< s
inline constexpr double kMaxDt = 1.0;           ///< s
inline constexpr double kMaxDuration = 86400.0; ///< s: time limit, timeouts, hold time
inline constexpr double kMaxTicks = 1e6;        ///< run.time_limit / controller.dt
inline constexpr double kMaxPlannerTime = 60.0; ///< s per planner query
inline constexpr double kMaxBarrierGain = 1e6;

/// Agent ids: 1-200 characters of [A-Za-z0-9_.-], not starting with '-'. They become
/// DDS keys (at most dds::kMaxAgentIdLength = 200 bytes), command-line arguments
/// and parts of file names.
inline constexpr std::size_t kMaxIdLength = 200;
/// The scenario's name (the same characters, not starting with '.' or '-'): output file names start with it.
inline constexpr std::size_t kMaxNameLength = 100;
/// Wall names: printable, at most this long (they appear only in messages).
inline constexpr std::size_t kMaxWallNameLength = 200;

inline bool id_char(char c) {
  // ASCII only, whatever the locale.
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '-' || c == '.';
}
inline bool valid_id(const std::string& id) {
  if (id.empty() || id.size() > kMaxIdLength || id[0] == '-') return false;
  for (char c : id)
    if (!id_char(c)) return false;
  return true;
}
inline bool valid_name(const std::string& name) {
  if (name.empty() || name.size() > kMaxNameLength || name[0] == '-' || name[0] == '.') return false;
  for (char c : name)
    if (!id_char(c)) return false;
  return true;
}
/// No control characters (bytes below 0x20, and 0x7f); UTF-8 is fine.
inline bool printable(const std::string& text) {
  for (char c : text)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return false;
  return true;
}
inline constexpr const char* kIdRule =
    "must use only letters, digits, '_', '-' and '.', and not start with '-'";
inline constexpr const char* kNameRule =
    "must use only letters, digits, '_', '-' and '.', and not start with '.' or '-'";

/// Overlap and shared-goal problems listed at most; the rest are counted.
inline constexpr std::size_t kMaxPairProblems = 100;

}  // namespace fleet::limits
