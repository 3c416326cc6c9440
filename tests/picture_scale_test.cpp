// Pictures at any scale: the same map in metres and in centimetres gives the same picture size and
// legible text; every robot is in the legend with its own colour; each radius's inflation is drawn
// in its robots' colour; nodes are not drawn as robots.
#include <cpsm/io/plan_file.hpp>
#include <cpsm/render/animation.hpp>
#include <cpsm/render/svg.hpp>
#include <cpsm/schedule/project.hpp>

#include <boost/property_tree/ptree.hpp>
#include <boost/property_tree/xml_parser.hpp>
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <functional>
#include <regex>
#include <set>
#include <sstream>

namespace cpsm {
namespace {

namespace pt = boost::property_tree;

/// A 40 x 20 warehouse-like map with `robots` robots, every length times `unit` (1: metres,
/// 100: centimetres); radii alternate 0.3 and 0.5.
PlanFile warehouse(double unit, std::size_t robots) {
  PlanFile plan;
  plan.workspace.bounds = {{0, 0}, {40 * unit, 20 * unit}};
  for (int k = 0; k < 6; ++k) {
    plan.workspace.obstacles.push_back(RectangleShape{{(4 + 6 * k) * unit, 4 * unit}, {(6 + 6 * k) * unit, 16 * unit}});
  }
  for (std::size_t i = 0; i < robots; ++i) {
    PlanRobot r;
    r.name = fmt::format("r{}", i + 1);
    r.radius = (i % 2 ? 0.5 : 0.3) * unit;
    const double y = (1 + 18.0 * static_cast<double>(i) / static_cast<double>(std::max<std::size_t>(robots, 2) - 1)) * unit;
    r.start = {1 * unit, y};
    r.goal = {39 * unit, 20 * unit - y};
    r.path = {r.start, r.goal};
    r.length = distance(r.start, r.goal);
    r.trajectory = {{0, r.start}, {r.length / unit, r.goal}};
    plan.robots.push_back(r);
  }
  plan.makespan = 40;
  return plan;
}

struct Svg {
  double width = 0, height = 0;
  std::vector<double> font_sizes;
  std::size_t legend_entries = 0;
  std::set<std::string> legend_colours;
  std::vector<std::pair<std::string, std::string>> inflation;  // radius, colour
};

Svg parse(const std::string& text) {
  std::istringstream in(text);
  pt::ptree tree;
  pt::read_xml(in, tree);
  Svg out;
  const pt::ptree& root = tree.get_child("svg");
  out.width = root.get<double>("<xmlattr>.width");
  out.height = root.get<double>("<xmlattr>.height");
  std::function<void(const pt::ptree&, double)> walk = [&](const pt::ptree& node, double font) {
    for (const auto& [name, child] : node) {
      if (name == "<xmlattr>") continue;
      double f = font;
      if (const auto attrs = child.get_child_optional("<xmlattr>")) {
        f = attrs->get<double>("font-size", font);
        if (attrs->get<std::string>("class", "") == "legend-entry") {
          ++out.legend_entries;
          out.legend_colours.insert(child.get<std::string>("line.<xmlattr>.stroke"));
        }
        if (attrs->get<std::string>("class", "") == "inflation") {
          out.inflation.push_back({attrs->get<std::string>("data-radius"), attrs->get<std::string>("stroke")});
        }
      }
      if (name == "text") out.font_sizes.push_back(f);
      walk(child, f);
    }
  };
  walk(root, root.get<double>("<xmlattr>.font-size"));
  return out;
}

TEST(PictureScale, MetresAndCentimetresGiveTheSamePictureWithLegibleText) {
  for (const double width : {600.0, 1200.0, 2400.0}) {
    SvgOptions options;
    options.width = width;
    const Svg metres = parse(render_plan_svg(warehouse(1, 12), options));
    const Svg centimetres = parse(render_plan_svg(warehouse(100, 12), options));
    EXPECT_DOUBLE_EQ(metres.width, width);
    EXPECT_DOUBLE_EQ(centimetres.width, width);
    EXPECT_NEAR(metres.height, centimetres.height, 1.0);
    EXPECT_LT(metres.height, 1.0 * width);  // a 2:1 map, legend and axes below it
    ASSERT_FALSE(metres.font_sizes.empty());
    for (const Svg* s : {&metres, &centimetres}) {
      for (const double f : s->font_sizes) {
        EXPECT_GE(f, 8.5) << "width " << width;           // legible
        EXPECT_LE(f, 0.03 * s->width) << "width " << width;  // never larger than the map's features
      }
    }
  }
}

TEST(PictureScale, TinyAndHugeMapsStayWithinTheirWidth) {
  // From a millimetre to a thousand kilometres across, the picture is as wide as asked.
  for (const double unit : {1e-3, 1.0, 1e3, 1e6}) {
    const std::string svg = render_plan_svg(warehouse(unit, 3));
    const Svg s = parse(svg);
    EXPECT_DOUBLE_EQ(s.width, 1000.0) << unit;
    EXPECT_LT(s.height, 1000.0) << unit;
    EXPECT_LT(svg.size(), 200'000u) << unit;
  }
}

TEST(PictureScale, EveryRobotInTheLegendInItsOwnColourAndEachRadiusInflatedInItsColour) {
  for (const std::size_t robots : {3u, 12u, 50u, 200u}) {
    const Svg s = parse(render_plan_svg(warehouse(1, robots)));
    EXPECT_EQ(s.legend_entries, robots);
    EXPECT_EQ(s.legend_colours.size(), robots) << "colours repeat among " << robots << " robots";
    ASSERT_EQ(s.inflation.size(), 2u);  // radii 0.5 and 0.3, largest first
    EXPECT_EQ(s.inflation[0].first, "0.5");
    EXPECT_EQ(s.inflation[0].second, "#1f77b4");  // r2's colour (the first robot of radius 0.5)
    EXPECT_EQ(s.inflation[1].second, "#d62728");  // r1's
  }
}

TEST(PictureScale, NodesAreDiamondsAndTheAnimationNamesItsRobots) {
  PlanFile plan = warehouse(1, 12);
  SvgOptions options;
  options.labels = {{"A", {20, 10}}};
  const std::string svg = render_plan_svg(plan, options);
  EXPECT_NE(svg.find("<g class=\"node\" data-node=\"A\"><polygon"), std::string::npos);
  const std::string html = render_animation_html(plan, build_project(plan));
  EXPECT_NE(html.find("robot-label"), std::string::npos);
  EXPECT_NE(html.find("\"colours\":[\"#d62728\""), std::string::npos);
  EXPECT_EQ(html.find("'r', passing"), std::string::npos);  // a lit node no longer grows into a disc
}

}  // namespace
}  // namespace cpsm
