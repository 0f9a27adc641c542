#include "fleet/control/orca.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "fleet/control/nominal_controller.hpp"
#include "fleet/geometry/neighbour_grid.hpp"

namespace fleet {
namespace orca {

namespace {

constexpr double kTiny = 1e-12;  // below this a length is treated as zero
constexpr double kLpEps = 1e-9;  // m/s: half-plane violations up to this count as satisfied

Vec2 perp_ccw(const Vec2& d) { return Vec2(-d.y(), d.x()); }
Vec2 perp_cw(const Vec2& d) { return Vec2(d.y(), -d.x()); }

/// Signed violation of h at v (positive when v lies outside h), m/s.
double violation(const HalfPlane& h, const Vec2& v) { return -(v - h.point).dot(h.normal); }

/// Directions of the two tangent lines from the origin to the disc D(q, r), |q| > r,
/// and the tangent points. "Left" is the counter-clockwise one.
struct Tangents {
  Vec2 left_dir, right_dir, left_point, right_point;
};

Tangents tangents(const Vec2& q, double r) {
  const double d2 = q.squaredNorm();
  const double leg = std::sqrt(std::max(0.0, d2 - r * r));
  Tangents t;
  // Rotate q by +-asin(r / |q|) and normalise: cos = leg / |q|, sin = r / |q|.
  t.left_dir = Vec2(q.x() * leg - q.y() * r, q.x() * r + q.y() * leg) / d2;
  t.right_dir = Vec2(q.x() * leg + q.y() * r, -q.x() * r + q.y() * leg) / d2;
  t.left_point = leg * t.left_dir;
  t.right_point = leg * t.right_dir;
  return t;
}

/// Candidate boundary point of a VO with its outward unit normal; keeps the one
/// nearest to v (earlier candidates win ties, so the choice is deterministic).
struct Nearest {
  Vec2 v;
  double best = std::numeric_limits<double>::infinity();
  Vec2 point{0.0, 0.0};
  Vec2 normal{1.0, 0.0};
  void offer(const Vec2& p, const Vec2& n) {
    const double d = (p - v).squaredNorm();
    if (d < best) {
      best = d;
      point = p;
      normal = n;
    }
  }
};

/// Optimum on the boundary line of planes[k] subject to planes[0..k) and the disc of
/// radius `max_speed`. Objective: closest point to `target`, or (direction mode)
/// furthest along the unit vector `target`. False when that set is empty.
bool solve_on_line(const std::vector<HalfPlane>& planes, std::size_t k, double max_speed,
                   const Vec2& target, bool direction, Vec2& result) {
  const HalfPlane& h = planes[k];
  const Vec2 d = perp_ccw(h.normal);  // v = h.point + t d
  const double pd = h.point.dot(d);
  const double disc = pd * pd - h.point.squaredNorm() + max_speed * max_speed;
  if (disc < 0.0) return false;  // the line misses the speed disc
  const double s = std::sqrt(disc);
  double lo = -pd - s, hi = -pd + s;
  for (std::size_t j = 0; j < k; ++j) {
    // (h.point + t d - p_j) . n_j >= 0  <=>  t (d . n_j) >= (p_j - h.point) . n_j
    const double den = d.dot(planes[j].normal);
    const double num = (planes[j].point - h.point).dot(planes[j].normal);
    if (std::abs(den) <= kTiny) {
      if (num > kLpEps) return false;  // parallel and excluding the whole line
      continue;
    }
    const double t = num / den;
    if (den > 0.0)
      lo = std::max(lo, t);
    else
      hi = std::min(hi, t);
    if (lo > hi + kLpEps) return false;
  }
  double t;
  if (lo > hi) {
    t = 0.5 * (lo + hi);  // empty only within the tolerance
  } else if (direction) {
    const double g = target.dot(d);
    t = g > 0.0 ? hi : (g < 0.0 ? lo : std::clamp(-pd, lo, hi));
  } else {
    t = std::clamp((target - h.point).dot(d), lo, hi);
  }
  result = h.point + t * d;
  return true;
}

/// Incremental 2-D LP; `direction` as in solve_on_line.
std::size_t lp2(const std::vector<HalfPlane>& planes, double max_speed, const Vec2& target,
                bool direction, Vec2& result) {
  if (direction) {
    result = max_speed * target;
  } else {
    const double n = target.norm();
    result = n > max_speed ? Vec2(target * (max_speed / n)) : target;
  }
  for (std::size_t k = 0; k < planes.size(); ++k) {
    if (violation(planes[k], result) <= kLpEps) continue;
    Vec2 next = result;
    if (!solve_on_line(planes, k, max_speed, target, direction, next)) return k;
    result = next;
  }
  return planes.size();
}

/// 3-D LP over (v, delta): minimise delta subject to every agent half-plane
/// violated by at most delta, the wall half-planes and the disc. Incremental over
/// the agent half-planes from `begin`: when plane i is violated by more than the
/// current delta, the optimum lies where its violation is the largest, i.e. on
/// {viol_j(v) <= viol_i(v), j < i}; there maximising v . n_i is a 2-D LP with the
/// wall half-planes and those "no worse than i" half-planes.
void lp3(const std::vector<HalfPlane>& planes, std::size_t obstacle_count, std::size_t begin,
         double max_speed, Vec2& result) {
  double delta = 0.0;
  std::vector<HalfPlane> sub;
  for (std::size_t i = begin; i < planes.size(); ++i) {
    if (violation(planes[i], result) <= delta + kLpEps) continue;
    const HalfPlane& hi = planes[i];
    sub.assign(planes.begin(), planes.begin() + static_cast<std::ptrdiff_t>(obstacle_count));
    for (std::size_t j = obstacle_count; j < i; ++j) {
      // viol_j <= viol_i  <=>  v . (n_j - n_i) >= p_j . n_j - p_i . n_i
      const Vec2 m = planes[j].normal - hi.normal;
      const double len = m.norm();
      if (len <= kTiny) continue;  // parallel, same side: j is never the worse one here
      const double c = planes[j].point.dot(planes[j].normal) - hi.point.dot(hi.normal);
      const Vec2 n = m / len;
      sub.push_back({n * (c / len), n});
    }
    Vec2 candidate = result;
    // Infeasible only through rounding (the 3-D optimum lies on this plane): keep
    // the previous velocity then.
    if (lp2(sub, max_speed, hi.normal, true, candidate) == sub.size()) result = candidate;
    delta = std::max(delta, violation(hi, result));
  }
}

}  // namespace

HalfPlane agent_half_plane(const Vec2& rel_pos, const Vec2& rel_vel, double radius,
                           const Vec2& velocity, double tau, double dt, bool tie_sign, double bias,
                           double responsibility) {
  const Vec2& p = rel_pos;
  // The VO boundary point is taken nearest to the relative velocity turned clockwise
  // by `bias` (see OrcaParams::symmetry_bias); u is still measured from rel_vel.
  const double cb = std::cos(bias), sb = std::sin(bias);
  const Vec2 w(cb * rel_vel.x() + sb * rel_vel.y(), -sb * rel_vel.x() + cb * rel_vel.y());
  const double dist2 = p.squaredNorm();
  const double r2 = radius * radius;
  Vec2 u, n;
  if (dist2 > r2) {
    // Not colliding: truncated cone with cutoff disc D(p / tau, R / tau).
    const double inv_tau = 1.0 / tau;
    const Vec2 wc = w - inv_tau * p;  // from the cutoff centre to w
    const double wc2 = wc.squaredNorm();
    const double along = wc.dot(p);
    // w projects onto the cutoff arc when the angle between wc and -p is below the
    // half-aperture of the cone (cos = R / |p|): -wc.p > R |wc|.
    if (along < 0.0 && along * along > r2 * wc2) {
      const double wl = std::sqrt(wc2);
      n = wl > kTiny ? Vec2(wc / wl) : Vec2(-p / std::sqrt(dist2));
      u = (radius * inv_tau - wl) * n;
    } else {
      // Project onto the nearer leg: the left one when w lies counter-clockwise of p.
      const Tangents t = tangents(p, radius);
      if (cross(p, w) > 0.0) {
        u = w.dot(t.left_dir) * t.left_dir - w;
        n = perp_ccw(t.left_dir);
      } else {
        u = w.dot(t.right_dir) * t.right_dir - w;
        n = perp_cw(t.right_dir);
      }
    }
  } else {
    // Already overlapping: resolve within one control period (cutoff D(p/dt, R/dt)).
    const double inv_dt = 1.0 / dt;
    const Vec2 wc = w - inv_dt * p;
    const double wl = wc.norm();
    if (wl > kTiny)
      n = wc / wl;
    else if (dist2 > kTiny * kTiny)
      n = -p / std::sqrt(dist2);
    else
      n = Vec2(tie_sign ? 1.0 : -1.0, 0.0);
    u = (radius * inv_dt - wl) * n;
  }
  // u = (boundary point) - rel_vel; this agent takes its share of it.
  u += w - rel_vel;
  return {velocity + responsibility * u, n};
}

HalfPlane obstacle_half_plane(const Vec2& position, const Vec2& velocity, double radius,
                              const Vec2& a, const Vec2& b, const Vec2& outward, double tau) {
  const Vec2 a1 = a - position, b1 = b - position;  // relative to the agent
  const Vec2 e = b1 - a1;
  const double len2 = e.squaredNorm();
  const bool point_like = len2 <= kTiny * kTiny;
  const double s = point_like ? 0.0 : std::clamp(-a1.dot(e) / len2, 0.0, 1.0);
  const Vec2 c = a1 + s * e;  // closest point of the edge
  const double dist = c.norm();
  if (dist <= radius) {
    // Overlapping (or touching): forbid any further approach.
    const Vec2 n = dist > kTiny ? Vec2(-c / dist) : outward;
    return {Vec2::Zero(), n};
  }

  // Boundary of the VO = left leg, right leg, and the part of the capsule scaled
  // by 1/tau that faces the origin (end arcs and at most one straight side).
  const double inv = 1.0 / tau;
  Nearest best{velocity};
  const Tangents ta = tangents(a1, radius), tb = tangents(b1, radius);
  // The capsule's legs: the more counter-clockwise left tangent, the more clockwise
  // right tangent (both discs span less than a half-turn seen from outside).
  const bool left_b = cross(ta.left_dir, tb.left_dir) > 0.0;
  const bool right_b = cross(ta.right_dir, tb.right_dir) < 0.0;
  const Vec2 ldir = left_b ? tb.left_dir : ta.left_dir;
  const Vec2 lstart = inv * (left_b ? tb.left_point : ta.left_point);
  const Vec2 rdir = right_b ? tb.right_dir : ta.right_dir;
  const Vec2 rstart = inv * (right_b ? tb.right_point : ta.right_point);
  best.offer(lstart + std::max(0.0, (velocity - lstart).dot(ldir)) * ldir, perp_ccw(ldir));
  best.offer(rstart + std::max(0.0, (velocity - rstart).dot(rdir)) * rdir, perp_cw(rdir));

  if (!point_like) {
    const double len = std::sqrt(len2);
    const Vec2 side_n = perp_cw(e) / len;
    for (const double sign : {1.0, -1.0}) {
      const Vec2 n = sign * side_n;
      if (n.dot(a1) > -radius) continue;  // this straight side faces away from the origin
      const Vec2 s0 = inv * (a1 + radius * n), s1 = inv * (b1 + radius * n);
      const double t = std::clamp((velocity - s0).dot(s1 - s0) / ((s1 - s0).squaredNorm()), 0.0, 1.0);
      best.offer(s0 + t * (s1 - s0), n);
    }
  }
  // End arcs: the point in the direction of v from the scaled centre, when it lies
  // on the end cap and faces the origin (otherwise the nearest point of that arc is
  // one of its ends, already offered by a leg or the straight side).
  const Vec2 ends[2] = {a1, b1};
  for (int k = 0; k < 2; ++k) {
    const Vec2& q = ends[k];
    const Vec2 centre = inv * q;
    const Vec2 to_v = velocity - centre;
    const double l = to_v.norm();
    const Vec2 m = l > kTiny ? Vec2(to_v / l) : Vec2(-q / q.norm());
    const bool on_cap = point_like || (k == 0 ? m.dot(e) <= 0.0 : m.dot(e) >= 0.0);
    if (on_cap && m.dot(q) <= -radius) best.offer(centre + (radius * inv) * m, m);
  }
  // Tangent at the nearest boundary point, full responsibility (u applied whole).
  return {best.point, best.normal};
}

std::size_t linear_program_2d(const std::vector<HalfPlane>& planes, double max_speed,
                              const Vec2& v_pref, Vec2& result) {
  return lp2(planes, max_speed, v_pref, false, result);
}

Vec2 solve_velocity(const std::vector<HalfPlane>& planes, std::size_t obstacle_count,
                    double max_speed, const Vec2& v_pref, bool* used_3d) {
  const Vec2 target = is_finite(v_pref) ? v_pref : Vec2::Zero();
  Vec2 v = Vec2::Zero();
  const std::size_t failed = lp2(planes, max_speed, target, false, v);
  if (used_3d) *used_3d = failed < planes.size();
  if (failed < planes.size()) {
    std::size_t begin = failed;
    if (failed < obstacle_count) {
      // The wall half-planes all contain v = 0; failing there is rounding only.
      v = Vec2::Zero();
      begin = obstacle_count;
    }
    lp3(planes, obstacle_count, begin, max_speed, v);
  }
  if (!is_finite(v)) v = Vec2::Zero();
  const double n = v.norm();
  if (n > max_speed) v *= max_speed / n;
  return v;
}

}  // namespace orca

namespace {
constexpr double kTinyLength = 1e-12;  // m
}  // namespace

struct OrcaAvoidance::Impl {
  const WallMap& walls;
  double dt;
  OrcaParams params;
  NeighbourGrid grid;
  std::vector<Vec2> positions;
  std::vector<std::size_t> candidates;
  std::vector<std::pair<double, std::size_t>> near;
  std::vector<WallContact> contacts;
  struct Edge {
    double dist;
    std::uint32_t wall;
    std::size_t edge;
  };
  std::vector<Edge> edges;
  std::vector<orca::HalfPlane> planes;

  std::size_t add_wall_planes(const BarrierAgent& a);
};

std::size_t OrcaAvoidance::Impl::add_wall_planes(const BarrierAgent& a) {
  const Vec2& p = a.state.position;
  const Vec2& v = a.state.velocity;
  const double tau = params.obstacle_time_horizon;
  const double radius = a.radius + params.safety_margin;
  // Beyond this distance an edge's VO starts above max_speed: it cannot bind.
  const double range = tau * a.max_speed + radius;
  walls.contacts(p, range, contacts);
  edges.clear();
  for (const WallContact& c : contacts) {
    const Polygon& w = walls.walls().at(c.wall);
    if (c.signed_distance < 0.0) {
      // Centre inside a wall (should not happen): head for its nearest boundary point.
      const Vec2 out = c.closest - p;
      const double l = out.norm();
      if (l > kTinyLength) planes.push_back({Vec2::Zero(), out / l});
      continue;
    }
    for (std::size_t e = 0; e < w.edge_count(); ++e) {
      const Vec2 s0 = w.edge_start(e), s1 = w.edge_end(e);
      const Vec2 d = s1 - s0;
      const double l2 = d.squaredNorm();
      const double t = l2 > 0.0 ? std::clamp((p - s0).dot(d) / l2, 0.0, 1.0) : 0.0;
      const double dist = (s0 + t * d - p).norm();
      if (dist <= range) edges.push_back({dist, c.wall, e});
    }
  }
  // Nearest edges first, so that farther ones are often already covered.
  std::sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) {
    return std::tie(x.dist, x.wall, x.edge) < std::tie(y.dist, y.wall, y.edge);
  });
  const double inv = 1.0 / tau;
  for (const Edge& ed : edges) {
    const Polygon& w = walls.walls()[ed.wall];
    const Vec2 s0 = w.edge_start(ed.edge), s1 = w.edge_end(ed.edge);
    // Skip the edge when its whole VO is already excluded by an earlier wall
    // half-plane: both scaled end discs lie on the forbidden side (a wall
    // half-plane's forbidden side is closed under scaling by s >= 1, since the
    // half-plane contains the origin, so the whole truncated cone is then excluded).
    const Vec2 c0 = inv * (s0 - p), c1 = inv * (s1 - p);
    const double rs = radius * inv;
    bool covered = false;
    for (const orca::HalfPlane& h : planes)
      if ((c0 - h.point).dot(h.normal) <= -rs && (c1 - h.point).dot(h.normal) <= -rs) {
        covered = true;
        break;
      }
    if (covered) continue;
    const Vec2 d = s1 - s0;
    const double l = d.norm();
    // Polygons are stored counter-clockwise: the outside is to the right of an edge.
    const Vec2 outward = l > kTinyLength ? Vec2(Vec2(d.y(), -d.x()) / l) : Vec2(1.0, 0.0);
    planes.push_back(orca::obstacle_half_plane(p, v, radius, s0, s1, outward, tau));
  }
  return planes.size();
}

OrcaAvoidance::OrcaAvoidance(const WallMap& walls, double dt) : OrcaAvoidance(walls, dt, OrcaParams{}) {}

OrcaAvoidance::OrcaAvoidance(const WallMap& walls, double dt, OrcaParams params)
    : impl_(std::make_unique<Impl>(Impl{walls, dt, params, {}, {}, {}, {}, {}, {}, {}})) {}

OrcaAvoidance::~OrcaAvoidance() = default;

void OrcaAvoidance::compute(const std::vector<BarrierAgent>& agents, const std::vector<Vec2>&,
                            const std::vector<Vec2>& v_pref, AvoidanceOutput& out) {
  Impl& m = *impl_;
  const std::size_t n = agents.size();
  out.u.assign(n, Vec2::Zero());
  out.fallback.assign(n, false);
  out.stats = {};
  m.positions.resize(n);
  for (std::size_t i = 0; i < n; ++i) m.positions[i] = agents[i].state.position;
  m.grid.build(m.positions, m.params.neighbour_dist);
  const std::size_t k_max = static_cast<std::size_t>(std::max(0, m.params.max_neighbours));

  for (std::size_t i = 0; i < n; ++i) {
    const BarrierAgent& a = agents[i];
    m.planes.clear();
    const std::size_t obstacle_count = m.add_wall_planes(a);

    // The k nearest neighbours, ordered by distance then index (deterministic).
    m.grid.query(a.state.position, m.params.neighbour_dist, i, m.candidates);
    m.near.clear();
    for (std::size_t j : m.candidates)
      m.near.push_back({(agents[j].state.position - a.state.position).squaredNorm(), j});
    const std::size_t keep = std::min(k_max, m.near.size());
    std::partial_sort(m.near.begin(), m.near.begin() + static_cast<std::ptrdiff_t>(keep), m.near.end());
    for (std::size_t q = 0; q < keep; ++q) {
      const BarrierAgent& b = agents[m.near[q].second];
      // A neighbour that cannot accelerate (an agent held as a static obstacle)
      // takes no share of the avoidance: this agent takes all of it.
      const double share = b.max_accel > 0.0 ? 0.5 : 1.0;
      m.planes.push_back(orca::agent_half_plane(
          b.state.position - a.state.position, a.state.velocity - b.state.velocity,
          a.radius + b.radius + m.params.safety_margin, a.state.velocity, m.params.time_horizon, m.dt,
          i < m.near[q].second, m.params.symmetry_bias, share));
    }
    out.stats.rows += static_cast<int>(m.planes.size());

    const Vec2 pref = i < v_pref.size() ? v_pref[i] : Vec2::Zero();
    const Vec2 v_new = orca::solve_velocity(m.planes, obstacle_count, a.max_speed, pref);

    // Track v_new with the double integrator: one period of u = (v_new - v) / dt,
    // clamped to |u| <= alpha. v + u dt then lies on the segment from v to v_new,
    // so |v| <= v_max is kept. Note: ORCA's collision-avoidance guarantee holds for
    // single integrators (velocity changes instantly); with the acceleration limit
    // the new velocity may be reached only after several periods, which weakens it.
    Vec2 u = clamp_norm((v_new - a.state.velocity) / m.dt, a.max_accel);
    if (!is_finite(u)) u = braking_acceleration(a.state.velocity, a.max_accel, m.dt);
    if (!is_finite(u)) u = Vec2::Zero();
    out.u[i] = u;
  }
}

}  // namespace fleet
