#include "fleet/barrier/barrier_constraints.hpp"

#include <gtest/gtest.h>

#include "fleet/geometry/wall_map.hpp"

#include <random>
#include <set>

using namespace fleet;

namespace {

BarrierAgent agent(Vec2 p, Vec2 v, double r = 0.2, double alpha = 1.0, double vmax = 0.5) {
  return {{p, v}, r, alpha, vmax};
}

// h along the continuous dynamics p' = v, v' = u, by central differences.
template <typename H>
double hdot_fd(const H& h, BarrierAgent a, BarrierAgent b, const Vec2& ua, const Vec2& ub) {
  const double e = 1e-6;
  auto shifted = [&](double s) {
    BarrierAgent x = a, y = b;
    x.state = {a.state.position + s * a.state.velocity, a.state.velocity + s * ua};
    y.state = {b.state.position + s * b.state.velocity, b.state.velocity + s * ub};
    return h(x, y);
  };
  return (shifted(e) - shifted(-e)) / (2 * e);
}

}  // namespace

TEST(BarrierConstraints, PairRowSlackIsHdotPlusGammaH3) {
  const BarrierParams p{1.7, 0.05, 1e-4};
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> pos(-2, 2), vel(-0.6, 0.6), acc(-1, 1);
  int checked = 0;
  while (checked < 200) {
    BarrierAgent a = agent({pos(rng), pos(rng)}, {vel(rng), vel(rng)}, 0.2, 1.0);
    BarrierAgent b = agent({pos(rng), pos(rng)}, {vel(rng), vel(rng)}, 0.25, 0.7);
    if ((a.state.position - b.state.position).norm() < 0.5) continue;  // keep away from the guard
    const Vec2 ua(acc(rng), acc(rng)), ub(acc(rng), acc(rng));
    const LinearRow row = pair_row(0, 1, a, b, p);
    const double h = pair_barrier(a, b, p);
    const double hdot = hdot_fd([&](const BarrierAgent& x, const BarrierAgent& y) { return pair_barrier(x, y, p); },
                                a, b, ua, ub);
    EXPECT_NEAR(row.slack({ua, ub}), hdot + p.gamma * h * h * h, 1e-6);
    ++checked;
  }
}

TEST(BarrierConstraints, WallRowSlackIsHdotPlusGammaH3ForTheHalfPlane) {
  const BarrierParams p{2.0, 0.05, 1e-4};
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> pos(0.5, 3), vel(-0.6, 0.6), acc(-1, 1);
  for (int k = 0; k < 200; ++k) {
    // Wall: the line y = 0 (closest point directly below the agent).
    BarrierAgent a = agent({pos(rng), pos(rng)}, {vel(rng), vel(rng)});
    const Vec2 c(a.state.position.x(), 0.0);
    const Vec2 u(acc(rng), acc(rng));
    const LinearRow row = wall_row(0, a, c, p);
    // Half-plane barrier with the normal fixed at (0, 1).
    auto h = [&](const BarrierAgent& x, const BarrierAgent&) {
      return std::sqrt(2 * x.max_accel * (x.state.position.y() - x.radius)) + x.state.velocity.y();
    };
    const double hv = h(a, a);
    EXPECT_NEAR(wall_barrier(a, c, p), hv, 1e-12);
    EXPECT_NEAR(row.slack({u}), hdot_fd(h, a, a, u, u) + p.gamma * hv * hv * hv, 1e-6);
  }
}

TEST(BarrierConstraints, ACentreInsideAWallIsNeverLetDeeper) {
  // The wall is the half-plane y < 0; the agent's centre is 0.1 m inside it, at rest.
  // Its closest boundary point is straight above: the way out. Found by fleet_chaos: the
  // row used to take p - c, which points deeper, for the normal, and let a robot that had
  // overlapped a wall drive straight through it.
  const BarrierParams p{1.0, 0.05, 1e-4};
  const BarrierAgent a = agent({1.0, -0.1}, {0.0, 0.0});
  const Vec2 c(1.0, 0.0);
  WallMap walls({Polygon({{-5, -5}, {5, -5}, {5, 0}, {-5, 0}})});
  std::vector<WallContact> contacts;
  walls.contacts(a.state.position, 1.0, contacts);
  ASSERT_EQ(contacts.size(), 1u);
  ASSERT_LT(contacts[0].signed_distance, 0.0);
  const LinearRow row = wall_row(0, a, contacts[0].closest, p, 0.0, contacts[0].signed_distance < 0.0);
  EXPECT_LT(row.slack({Vec2(0.0, -1.0)}), 0.0) << "deeper into the wall is refused";
  EXPECT_GT(row.slack({Vec2(0.0, 1.0)}), 0.0) << "out of it is allowed";
  // The builder takes the inside into account by itself.
  BarrierBuilder b(walls, p);
  std::vector<LinearRow> rows;
  b.build({a}, rows);
  ASSERT_FALSE(rows.empty());
  EXPECT_LT(rows[0].slack({Vec2(0.0, -1.0)}), 0.0);
}

TEST(BarrierConstraints, SpeedRowKeepsNextSpeedWithinLimit) {
  const BarrierParams p{1.0, 0.05, 1e-4};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ang(0, 2 * M_PI), mag(0, 1), spd(0.01, 0.5);
  int satisfied = 0;
  for (int k = 0; k < 5000; ++k) {
    const double th = ang(rng), s = spd(rng);
    BarrierAgent a = agent({0, 0}, s * Vec2(std::cos(th), std::sin(th)));
    LinearRow row;
    ASSERT_TRUE(speed_row(0, a, p, row));
    const double ph = ang(rng);
    const Vec2 u = mag(rng) * Vec2(std::cos(ph), std::sin(ph));  // ||u|| <= alpha = 1
    if (row.slack({u}) < 0) continue;
    ++satisfied;
    EXPECT_LE((a.state.velocity + p.dt * u).norm(), a.max_speed + 1e-12);
  }
  EXPECT_GT(satisfied, 1000);
  LinearRow none;
  EXPECT_FALSE(speed_row(0, agent({0, 0}, {0, 0}), p, none));
}

TEST(BarrierConstraints, EveryRowHasAKeyThatNamesTheSameConstraintNextTick) {
  // Wall, pair and speed rows of agents with ids: one distinct key per row, the same
  // on a rebuild (the filter warm-starts multipliers by them); none without an id.
  WallMap walls({Polygon::thick_segment(Vec2(-10, 0), Vec2(10, 0), 0.2)});
  BarrierBuilder builder(walls, {1.0, 0.05, 1e-4});
  std::vector<BarrierAgent> agents;
  for (int k = 0; k < 12; ++k) {
    BarrierAgent a = agent({-3.0 + 0.5 * k, 0.35 + 0.1 * (k % 3)}, {0.1 * (k % 2), -0.2});
    a.id = 100 + k;
    agents.push_back(a);
  }
  std::vector<LinearRow> rows;
  builder.build(agents, rows);
  const std::vector<std::uint64_t> keys = builder.row_keys();
  ASSERT_EQ(keys.size(), rows.size());
  std::set<std::uint64_t> distinct(keys.begin(), keys.end());
  EXPECT_EQ(distinct.size(), keys.size());
  EXPECT_EQ(distinct.count(BarrierBuilder::kNoRowKey), 0u);
  bool pair = false, wall = false, speed = false;
  for (const LinearRow& r : rows) (r.j != kNoAgent ? pair : (r.ai.y() != 0.0 && r.ai.x() == 0.0 ? wall : speed)) = true;
  EXPECT_TRUE(pair && wall && speed);
  builder.build(agents, rows);
  EXPECT_EQ(builder.row_keys(), keys);
  for (BarrierAgent& a : agents) a.id = -1;
  builder.build(agents, rows);
  for (const std::uint64_t k : builder.row_keys()) EXPECT_EQ(k, BarrierBuilder::kNoRowKey);
}

TEST(BarrierConstraints, RowsBeyondTheCutoffAreImpliedByTheInputBounds) {
  const BarrierParams p{1.0, 0.05, 1e-4};
  const double a = 2.0, closing = 1.0;
  const double s = row_cutoff_gap(a, closing, p.gamma);
  EXPECT_GT(s, 0.5);
  EXPECT_LT(s, 3.0);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> ang(0, 2 * M_PI), frac(0, 1);
  for (int k = 0; k < 2000; ++k) {
    const double d = 0.4 + s * (1.0 + 2.0 * frac(rng));
    const double th = ang(rng);
    BarrierAgent x = agent({0, 0}, 0.5 * frac(rng) * Vec2(std::cos(ang(rng)), std::sin(ang(rng))));
    BarrierAgent y = agent(d * Vec2(std::cos(th), std::sin(th)),
                           0.5 * frac(rng) * Vec2(std::cos(ang(rng)), std::sin(ang(rng))));
    // |n.(u_i - u_j)| <= alpha_i + alpha_j, so b >= a means no input can violate it.
    EXPECT_GE(pair_row(0, 1, x, y, p).b, a - 1e-9);
  }
  // Just inside the cutoff a head-on approach at full closing speed does bind.
  BarrierAgent x = agent({0, 0}, {0.5, 0}), y = agent({0.4 + 0.9 * s, 0}, {-0.5, 0});
  EXPECT_LT(pair_row(0, 1, x, y, p).b, a);
}

TEST(BarrierConstraints, BuilderMatchesAllPairsOnTheRowsThatCanBind) {
  const WallMap walls(std::vector<Polygon>{Polygon::thick_segment({-10, 0}, {10, 0}, 0.2)});
  BarrierBuilder builder(walls, {1.0, 0.05, 1e-4});
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> px(-8, 8), py(0.4, 8), v(-0.35, 0.35);
  std::vector<BarrierAgent> agents;
  while (agents.size() < 120) {
    BarrierAgent a = agent({px(rng), py(rng)}, {v(rng), v(rng)});
    bool ok = true;
    for (const auto& b : agents) ok &= (a.state.position - b.state.position).norm() > 0.45;
    if (ok) agents.push_back(a);
  }
  std::vector<LinearRow> fast, all;
  builder.build(agents, fast);
  builder.build_all_pairs(agents, all);
  EXPECT_LT(fast.size(), all.size());
  // Every row the grid dropped is implied by the input bounds.
  std::size_t binding = 0;
  for (const LinearRow& r : all) {
    if (r.j == kNoAgent) continue;
    const double reach = agents[r.i].max_accel + agents[r.j].max_accel;
    if (r.b < reach) {
      ++binding;
      bool found = false;
      for (const LinearRow& f : fast) found |= f.i == r.i && f.j == r.j;
      EXPECT_TRUE(found) << r.i << "-" << r.j;
    }
  }
  EXPECT_GT(binding, 0u);
}

TEST(BarrierConstraints, DelayedAgentsGetInflatedDiscsWhereTheStateLeavesRoom) {
  // A command delay tau wants the barrier radius grown by v_max tau. With room for it
  // (free space at least twice the margin) the rows are those of the bigger discs,
  // and still exact: slack = h_dot + gamma h^3.
  const BarrierParams p{1.3, 0.05, 1e-4};
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> pos(-2, 2), vel(-0.6, 0.6), acc(-1, 1), tau(0.0, 0.15);
  int checked = 0;
  while (checked < 200) {
    BarrierAgent a = agent({pos(rng), pos(rng)}, {vel(rng), vel(rng)}, 0.2, 1.0);
    BarrierAgent b = agent({pos(rng), pos(rng)}, {vel(rng), vel(rng)}, 0.25, 0.7);
    a.delay = tau(rng);
    b.delay = checked % 3 == 0 ? 0.0 : tau(rng);
    const Vec2 dp = a.state.position - b.state.position;
    const double closing = dp.dot(a.state.velocity - b.state.velocity) / dp.norm();
    const double free = dp.norm() - 0.45 - (closing < 0 ? closing * closing / (2 * 1.7) : 0.0);
    const double m = delay_margin(a) + delay_margin(b);
    if (free < 2 * m + 1e-6 || dp.norm() < 0.7) continue;  // room for all of it; away from the guard
    const Vec2 ua(acc(rng), acc(rng)), ub(acc(rng), acc(rng));
    const LinearRow row = pair_row(0, 1, a, b, p);
    const double h = pair_barrier(a, b, p);
    const double hdot = hdot_fd([&](const BarrierAgent& x, const BarrierAgent& y) { return pair_barrier(x, y, p); },
                                a, b, ua, ub);
    EXPECT_NEAR(row.slack({ua, ub}), hdot + p.gamma * h * h * h, 1e-6);
    BarrierAgent a2 = a, b2 = b;  // the same as bigger discs without delay
    a2.radius += delay_margin(a);
    b2.radius += delay_margin(b);
    a2.delay = b2.delay = 0.0;
    EXPECT_NEAR(pair_row(0, 1, a2, b2, p).b, row.b, 1e-12);
    ++checked;
  }
  BarrierAgent x = agent({0, 0}, {0.3, 0.1});
  EXPECT_EQ(delay_margin(x), 0.0);
  x.delay = 0.1;
  EXPECT_NEAR(delay_margin(x), 0.05, 1e-15);  // v_max 0.5 m/s for 0.1 s
}

TEST(BarrierConstraints, ADelayMarginNeverTakesAStateOutOfItsSafeSet) {
  // Where there is no room the margin shrinks: h >= 0 without it implies h >= 0 with
  // it, for pairs and walls, so growing a margin never makes a feasible row demand more
  // than braking. And it is never more than wanted, never negative.
  const BarrierParams p{1.3, 0.05, 1e-4};
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> pos(-0.8, 0.8), vel(-0.6, 0.6), tau(0.0, 0.5);
  int safe = 0, clamped = 0;
  for (int t = 0; t < 5000; ++t) {
    BarrierAgent a = agent({pos(rng), pos(rng)}, {vel(rng), vel(rng)}, 0.2, 1.0);
    BarrierAgent b = agent({pos(rng), pos(rng)}, {vel(rng), vel(rng)}, 0.2, 0.7);
    if ((a.state.position - b.state.position).norm() < 0.41) continue;
    BarrierAgent a0 = a, b0 = b;
    a.delay = tau(rng);
    b.delay = tau(rng);
    const double h0 = pair_barrier(a0, b0, p), h = pair_barrier(a, b, p);
    EXPECT_LE(h, h0 + 1e-12);
    if (h0 >= 0.0) {
      ++safe;
      EXPECT_GE(h, -1e-12) << t;
      clamped += h > pair_barrier([&] { BarrierAgent c = a0; c.radius += delay_margin(a); return c; }(),
                                  [&] { BarrierAgent c = b0; c.radius += delay_margin(b); return c; }(), p) + 1e-9;
    }
    const Vec2 wall(1.0, a.state.position.y());
    if (wall_barrier(a0, wall, p) >= 0.0) {
      EXPECT_GE(wall_barrier(a, wall, p), -1e-12);
    }
  }
  EXPECT_GT(safe, 500);
  EXPECT_GT(clamped, 50);  // the clamp was exercised
  EXPECT_EQ(usable_margin(1.0, 0.0, 1.0, 0.3), 0.3);
  EXPECT_EQ(usable_margin(0.2, 0.0, 1.0, 0.3), 0.1);   // half the free space
  EXPECT_EQ(usable_margin(0.1, -1.0, 1.0, 0.3), 0.0);  // already inside its stopping distance
  EXPECT_EQ(usable_margin(1.0, 0.0, 1.0, -1.0), 0.0);
}

TEST(BarrierConstraints, AHeldMarginStaysWhileTheStateLeavesItRoomAndNeverLeavesItsSafeSet) {
  // With a margin held from last tick: a state in the safe set of the held margin is in
  // that of the new one, and keeps at least the held margin (up to what is wanted).
  // Without memory the margin is half the free space, and at rest it lets the pair
  // close to the base radii; with it, the pair keeps the whole margin.
  const BarrierParams p{1.3, 0.05, 1e-4};
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> pos(-0.8, 0.8), vel(-0.6, 0.6), tau(0.0, 0.5), frac(0.0, 1.2);
  int inside = 0, kept = 0;
  for (int t = 0; t < 5000; ++t) {
    BarrierAgent a = agent({pos(rng), pos(rng)}, {vel(rng), vel(rng)}, 0.2, 1.0);
    BarrierAgent b = agent({pos(rng), pos(rng)}, {vel(rng), vel(rng)}, 0.2, 0.7);
    if ((a.state.position - b.state.position).norm() < 0.41) continue;
    a.delay = tau(rng);
    b.delay = tau(rng);
    const double wanted = delay_margin(a) + delay_margin(b);
    const double held = frac(rng) * wanted;
    const double m = pair_margin(a, b, held);
    EXPECT_GE(m, 0.0);
    EXPECT_LE(m, wanted + 1e-15);
    BarrierAgent ah = a, bh = b;  // the held margin as fixed bigger discs
    ah.radius += held;
    ah.delay = bh.delay = 0.0;
    if (pair_barrier(ah, bh, p) >= 0.0) {
      EXPECT_GE(pair_barrier(a, b, p, held), -1e-12) << t;
    }
    // Inside the held margin's safe set (free space, after braking, beyond it): kept.
    const Vec2 dp = a.state.position - b.state.position;
    const double closing = dp.dot(a.state.velocity - b.state.velocity) / dp.norm();
    const double free = dp.norm() - 0.4 - (closing < 0.0 ? closing * closing / (2 * 1.7) : 0.0);
    if (free < held) continue;
    ++inside;
    EXPECT_GE(m, std::min(held, wanted) - 1e-12) << t;
    kept += m > pair_margin(a, b) + 1e-9;  // more than a row without memory takes
  }
  EXPECT_GT(inside, 500);
  EXPECT_GT(kept, 0);

  // Two delayed agents closing in: the builder grants the full margin while they are
  // far apart and keeps it as they come closer; a fresh builder, or agents without an
  // id, take half of what is left.
  WallMap none;
  BarrierBuilder builder(none, p), fresh(none, p);
  BarrierAgent x = agent({0, 0}, {0, 0}), y = agent({1.5, 0}, {0, 0});
  x.delay = y.delay = 0.1;  // 0.05 m each
  x.id = 0;
  y.id = 1;
  std::vector<LinearRow> rows, fresh_rows;
  const auto row_b = [&](const std::vector<LinearRow>& r) {
    for (const LinearRow& row : r)
      if (row.j == 1) return row.b;
    ADD_FAILURE() << "no pair row";
    return 0.0;
  };
  for (double gap = 1.1; gap >= 0.1; gap -= 0.05) {  // at rest, a step closer each tick
    y.state.position.x() = 0.4 + gap;
    builder.build({x, y}, rows);
  }
  // 0.1 m apart at rest: exactly the 0.1 m margin is kept (h = 0 on the bigger discs).
  BarrierAgent xb = x, yb = y;
  xb.radius += 0.05;
  yb.radius += 0.05;
  xb.delay = yb.delay = 0.0;
  EXPECT_NEAR(row_b(rows), pair_row(0, 1, xb, yb, p).b, 1e-9);
  fresh.build({x, y}, fresh_rows);
  EXPECT_GT(row_b(fresh_rows), row_b(rows) + 1e-3);  // half the gap only: a looser row
  x.id = y.id = -1;
  builder.build({x, y}, rows);
  EXPECT_NEAR(row_b(rows), row_b(fresh_rows), 1e-12);
}
