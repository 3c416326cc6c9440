// The conflict finder's two closed forms of "where one move comes within d of another": the
// capsule cut (near_interval) and the swept chord (SweptNearRange), which the slices of every
// zone use. They must name the same lowest point of the other segment, on a seeded family of
// pairs: crossing at every angle, nearly and exactly parallel, touching, far apart, at map
// scales from millimetres to kilometres, and sub-ranges from a point to the whole segment,
// among them a zone's first and last slices (which end where the other's reach ends).
#include "schedule/near_range.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace cpsm {
namespace {

// The distance from the other's point at t to the sub-segment S([u0, u1]).
double gap(Vec2 s0, Vec2 s1, Vec2 o0, Vec2 o1, double u0, double u1, double t) {
  return point_segment_distance(lerp(o0, o1, t), lerp(s0, s1, u0), lerp(s0, s1, u1));
}

TEST(NearRange, SweptChordMatchesTheCapsuleCutOnASeededFamily) {
  std::mt19937_64 rng(20261218);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int compared = 0, both_near = 0;
  double worst = 0;  // the largest difference of the two lowest points, in units of d
  for (int trial = 0; trial < 200000; ++trial) {
    const double scale = std::pow(10.0, -3 + 7 * unit(rng));  // 1 mm .. 10 km maps
    const double d = scale * (0.001 + 0.2 * unit(rng));
    const Vec2 s0{scale * unit(rng), scale * unit(rng)};
    const double angle = 2 * M_PI * unit(rng), length = scale * (0.01 + unit(rng));
    const Vec2 s1 = s0 + Vec2{std::cos(angle), std::sin(angle)} * length;
    // The other: at a random angle, or (a tenth each) exactly or nearly parallel to S.
    double other_angle = 2 * M_PI * unit(rng);
    const int kind = trial % 10;
    if (kind == 0) other_angle = angle + (unit(rng) < 0.5 ? 0.0 : M_PI);
    if (kind == 1) other_angle = angle + 1e-9 * (unit(rng) - 0.5);
    const Vec2 mid = lerp(s0, s1, unit(rng));
    const Vec2 off = Vec2{unit(rng) - 0.5, unit(rng) - 0.5} * (4 * d);  // near, touching or apart
    const double other_length = scale * (0.01 + unit(rng));
    const Vec2 dir{std::cos(other_angle), std::sin(other_angle)};
    const double along = unit(rng);
    const Vec2 o0 = mid + off - dir * (other_length * along), o1 = o0 + dir * other_length;
    double u0 = unit(rng), u1 = unit(rng);
    if (u0 > u1) std::swap(u0, u1);
    if (trial % 7 == 0) u1 = u0;               // one point of S
    if (trial % 11 == 0) u0 = 0, u1 = 1;       // all of it
    if (trial % 3 == 0) {
      // A zone's first or last slice: it ends where S leaves the other's reach, so that the
      // other's nearest point there is at its end (a chord that just touches t = 0 or 1).
      double a = 0, b = 0;
      if (detail::near_interval(s0, s1, o0, o1, d, a, b, nullptr)) {
        if (trial % 2 == 0) u0 = a, u1 = std::min(b, a + (b - a) * unit(rng));
        else u1 = b, u0 = std::max(a, b - (b - a) * unit(rng));
      }
    }

    double lo = 0, hi = 0, low = 0;
    const bool capsule = detail::near_interval(o0, o1, lerp(s0, s1, u0), lerp(s0, s1, u1), d, lo, hi, nullptr);
    const bool swept = detail::SweptNearRange(s0, s1, o0, o1, d).lowest(u0, u1, low);
    ++compared;
    if (capsule != swept) {
      // Only where the two segments just touch (a tangent, within rounding) may they disagree:
      // the disagreeing side's point is then at distance d from S.
      const double t = capsule ? lo : low;
      EXPECT_NEAR(gap(s0, s1, o0, o1, u0, u1, t), d, 1e-7 * d) << "trial " << trial;
      continue;
    }
    if (!capsule) continue;
    ++both_near;
    // The same lowest point: equal to a small fraction of d along the other segment, and the
    // swept chord's is within d of S (never a point that is not near).
    const double apart = std::abs(lo - low) * other_length / d;
    worst = std::max(worst, apart);
    EXPECT_LT(apart, 1e-6) << "trial " << trial << " capsule " << lo << " swept " << low;
    EXPECT_LE(gap(s0, s1, o0, o1, u0, u1, low), d * (1 + 1e-9)) << "trial " << trial;
  }
  EXPECT_GT(both_near, compared / 5);  // the family is not all far apart
  RecordProperty("worst_difference_in_d", std::to_string(worst));
}

TEST(NearRange, ExactlyParallelAndPointCases) {
  // Side by side at distance 1, d = 2: the whole other segment is near the whole of S.
  double low = -1;
  ASSERT_TRUE(detail::SweptNearRange({0, 0}, {10, 0}, {0, 1}, {10, 1}, 2).lowest(0, 1, low));
  EXPECT_DOUBLE_EQ(low, 0);
  // The same lanes 3 apart: never near.
  EXPECT_FALSE(detail::SweptNearRange({0, 0}, {10, 0}, {0, 3}, {10, 3}, 2).lowest(0, 1, low));
  // Head-on on one line: S's last tenth [9, 10] against the other from x = 20 back to 0, d = 1:
  // the other is near from x = 11, that is t = 0.45.
  ASSERT_TRUE(detail::SweptNearRange({0, 0}, {10, 0}, {20, 0}, {0, 0}, 1).lowest(0.9, 1, low));
  EXPECT_NEAR(low, 0.45, 1e-12);
  // A perpendicular crossing at the middle of both, d = 1, S's sub-range [0.5, 0.5]: the other
  // (from y = -5 to 5, length 10) is near for |y| < 1, so from t = 0.4.
  ASSERT_TRUE(detail::SweptNearRange({-5, 0}, {5, 0}, {0, -5}, {0, 5}, 1).lowest(0.5, 0.5, low));
  EXPECT_NEAR(low, 0.4, 1e-12);
  // Just out of reach by a sub-range: S's first fifth ends 3 from the other's line.
  EXPECT_FALSE(detail::SweptNearRange({-5, 0}, {5, 0}, {0, -5}, {0, 5}, 1).lowest(0, 0.2, low));
}

}  // namespace
}  // namespace cpsm
