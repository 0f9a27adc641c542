#include "fleet/scenario/scenario.hpp"

namespace fleet {

WallMap WorldSpec::wall_map() const {
  std::vector<Polygon> shapes;
  shapes.reserve(walls.size());
  for (const WallSpec& w : walls) shapes.push_back(w.shape);
  return WallMap(std::move(shapes));
}

std::string Scenario::where(const SourceMark& mark) const {
  if (mark.line <= 0) return source;
  return source + ":" + std::to_string(mark.line) + ":" + std::to_string(mark.column);
}

std::string Scenario::where(const std::vector<SourceMark>& list, std::size_t i) const {
  return i < list.size() ? where(list[i]) : source;
}

}  // namespace fleet
