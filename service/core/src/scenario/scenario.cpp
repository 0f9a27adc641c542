#include "fleet/scenario/scenario.hpp"

namespace fleet {

WallMap WorldSpec::wall_map() const {
  std::vector<Polygon> shapes;
  shapes.reserve(walls.size());
  for (const WallSpec& w : walls) shapes.push_back(w.shape);
  return WallMap(std::move(shapes));
}

std::vector<Polygon> bounds_walls(const Aabb& b) {
  const double t = kBoundsWallThickness;
  auto box = [](double x0, double y0, double x1, double y1) {
    return Polygon({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}});
  };
  return {box(b.min.x() - t, b.min.y() - t, b.min.x(), b.max.y() + t),   // left
          box(b.max.x(), b.min.y() - t, b.max.x() + t, b.max.y() + t),   // right
          box(b.min.x() - t, b.min.y() - t, b.max.x() + t, b.min.y()),   // bottom
          box(b.min.x() - t, b.max.y(), b.max.x() + t, b.max.y() + t)};  // top
}

WallMap WorldSpec::enclosed_wall_map() const {
  std::vector<Polygon> shapes;
  shapes.reserve(walls.size() + 4);
  for (const WallSpec& w : walls) shapes.push_back(w.shape);
  for (Polygon& p : bounds_walls(bounds)) shapes.push_back(std::move(p));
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
