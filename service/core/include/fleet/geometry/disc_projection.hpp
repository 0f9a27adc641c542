#pragma once
// Euclidean projection onto the intersection of two discs, for acceleration sets
// such as {|u| <= alpha} ∩ {|v + u dt| <= v_max} (units of the caller).
#include "fleet/geometry/vec2.hpp"

namespace fleet {

/// The point of {|u| <= alpha} ∩ {|u - c| <= rho} nearest to x. When the two discs
/// are disjoint, the point of the first nearest to the second.
Vec2 project_two_discs(const Vec2& x, double alpha, const Vec2& c, double rho);

}  // namespace fleet
