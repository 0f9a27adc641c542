#include "fleet/geometry/disc_projection.hpp"

#include <algorithm>
#include <cmath>

namespace fleet {

namespace {
Vec2 clamp_to(const Vec2& u, double r) {
  const double n = u.norm();
  return n > r ? Vec2(u * (r / n)) : u;
}
}  // namespace

Vec2 project_two_discs(const Vec2& x, double alpha, const Vec2& c, double rho) {
  const auto in_a = [&](const Vec2& q) { return q.norm() <= alpha * (1.0 + 1e-13); };
  const auto in_b = [&](const Vec2& q) { return (q - c).norm() <= rho * (1.0 + 1e-13); };
  if (in_a(x) && in_b(x)) return x;
  const Vec2 pa = clamp_to(x, alpha);
  if (in_b(pa)) return pa;
  const Vec2 pb = c + clamp_to(x - c, rho);
  if (in_a(pb)) return pb;
  const double dist = c.norm();
  if (dist <= 0.0) return rho < alpha ? pb : pa;  // concentric: the smaller disc
  const Vec2 e = c / dist;
  if (dist >= alpha + rho) return alpha * e;  // disjoint: nearest point of A to B
  if (dist + std::min(alpha, rho) <= std::max(alpha, rho)) return rho < alpha ? pb : pa;  // nested
  // The projection is a corner: one of the two points where the circles cross.
  const double x0 = (alpha * alpha - rho * rho + dist * dist) / (2.0 * dist);
  const double h = std::sqrt(std::max(0.0, alpha * alpha - x0 * x0));
  const Vec2 perp(-e.y(), e.x());
  const Vec2 q1 = x0 * e + h * perp, q2 = x0 * e - h * perp;
  return (q2 - x).squaredNorm() < (q1 - x).squaredNorm() ? q2 : q1;
}

}  // namespace fleet
