// Fuzz target: the verifier on plans built from the bytes (a few robots with a few knots,
// rectangles, circles and triangles, radius 0 included). A plan the verifier passes must also
// pass an independent sampled check; one it fails must say why.
#include <cpsm/verify/verify.hpp>

#include <cstdint>

#include "bytes.hpp"
#include "sampled_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cpsm;
  fuzz::Bytes in(data, size);
  PlanFile plan;
  plan.workspace.bounds = {{0, 0}, {100, 100}};
  const int obstacles = in.range(0, 3);
  for (int o = 0; o < obstacles; ++o) {
    switch (in.range(0, 2)) {
      case 0: {
        const Vec2 a{in.real(0, 100), in.real(0, 100)};
        plan.workspace.obstacles.push_back(RectangleShape{a, a + Vec2{in.real(0.5, 40), in.real(0.5, 40)}});
        break;
      }
      case 1:
        plan.workspace.obstacles.push_back(CircleShape{{in.real(0, 100), in.real(0, 100)}, in.real(0.5, 20)});
        break;
      default: {
        Ring tri;
        for (int k = 0; k < 3; ++k) tri.push_back({in.real(0, 100), in.real(0, 100)});
        plan.workspace.obstacles.push_back(PolygonShape{tri});
      }
    }
  }
  if (in.range(0, 3) == 0) {
    const double m = in.real(0, 10);
    plan.workspace.boundary = Ring{{m, m}, {100 - m, m}, {100 - m, 100 - m}, {m, 100 - m}};
  }
  const int robots = in.range(1, 3);
  for (int i = 0; i < robots; ++i) {
    PlanRobot r;
    r.name = std::string(1, 'r').append(std::to_string(i + 1));
    r.radius = in.range(0, 3) == 0 ? 0.0 : in.real(0, 10);
    r.max_speed = 1e3;
    const int knots = in.range(1, 5);
    double t = in.real(0, 5);
    for (int k = 0; k < knots; ++k) {
      r.trajectory.push_back({t, {in.real(0, 100), in.real(0, 100)}});
      t += in.range(0, 4) == 0 ? 0.0 : in.real(0.01, 50);
    }
    r.start = r.trajectory.front().p;
    r.goal = r.trajectory.back().p;
    for (const Knot& k : r.trajectory) r.path.push_back(k.p);
    plan.robots.push_back(r);
  }
  const VerifyReport report = verify_plan(plan);
  if (report.ok()) {
    if (fuzz::worst_sampled_overlap(plan) > 1e-6) fuzz::defect("the verifier passed a plan that collides");
  } else {
    for (const Violation& v : report.violations) {
      if (v.message.empty()) fuzz::defect("a violation without a message");
    }
  }
  return 0;
}
