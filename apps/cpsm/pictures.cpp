#include "commands.hpp"

#include <cpsm/plan/assemble.hpp>
#include <cpsm/render/animation.hpp>
#include <cpsm/render/charts.hpp>
#include <cpsm/render/png.hpp>
#include <cpsm/render/svg.hpp>

#include <filesystem>
#include <fmt/format.h>

namespace cpsm::cli {

PictureFiles PictureFiles::beside(const std::string& map_svg) {
  const std::filesystem::path p(map_svg);
  const std::string stem = (p.parent_path() / p.stem()).string();
  PictureFiles f;
  f.map = map_svg;
  f.sweep = stem + "-sweep.svg";
  f.project = stem + "-project.svg";
  f.schedule = stem + "-schedule.svg";
  return f;
}

namespace {
std::string png_beside(const std::string& svg) {
  return std::filesystem::path(svg).replace_extension(".png").string();
}
}  // namespace

void reserve_pictures(OutputSet& out, const PictureFiles& files, const std::string& option) {
  for (const std::string* svg : {&files.map, &files.sweep, &files.project, &files.schedule}) {
    if (svg->empty()) continue;
    out.reserve(*svg, option);
    if (files.png) out.reserve(png_beside(*svg), option);
  }
  if (!files.html.empty()) out.reserve(files.html, option);
}

void stage_pictures(OutputSet& out, const PlanFile& plan, const ProjectDiagram& project,
                    const PictureFiles& files, std::optional<double> safe_time, const std::string& title,
                    double width) {
  // Pictures are drawn only when asked for (a project diagram of 10,000 robots is not free).
  auto stage_svg = [&](const std::string& path, const auto& draw) {
    if (path.empty()) return;
    std::string svg = draw();
    if (svg.empty()) return;
    std::string png = files.png ? svg_to_png(svg) : std::string();
    out.stage(path, std::move(svg));
    if (files.png) out.stage(png_beside(path), std::move(png));
  };
  std::vector<std::string> names;
  for (const PlanRobot& r : plan.robots) names.push_back(r.name);
  SvgOptions map;
  map.title = title;
  map.width = width;
  for (const MeetingPlace& place : meeting_places(project)) map.labels.push_back({place.name, place.where});
  stage_svg(files.map, [&] { return render_plan_svg(plan, map); });
  stage_svg(files.sweep, [&] { return render_sweep_svg(plan); });
  stage_svg(files.project, [&] { return render_project_svg(project, names); });
  ScheduleChartOptions chart;
  chart.safe_time = safe_time;
  stage_svg(files.schedule, [&] { return render_schedule_svg(plan, project, chart); });
  if (!files.html.empty()) out.stage(files.html, render_animation_html(plan, project, title));
}

void stage_failure_pictures(OutputSet& out, const Scenario& scenario, const SolveResult& solved,
                            const PictureFiles& files, const std::string& title, double width) {
  if (files.map.empty() && files.html.empty()) return;
  auto name = [&](std::size_t r) { return scenario.robots[r].name; };
  // What was planned: the finished plan where there is one (its collisions marked), else each
  // robot's path (or its start and goal alone) without timing.
  const PlanFile plan = solved.plan ? *solved.plan : planned_so_far(scenario, solved.paths);
  SvgOptions options;
  options.title = title;
  options.width = width;
  std::string names;
  for (std::size_t k = 0; k < solved.culprits.size() && k < 12; ++k) {
    names += (k ? ", " : "") + name(solved.culprits[k]);
    options.highlight.push_back(name(solved.culprits[k]));
  }
  if (solved.culprits.size() > 12) names += fmt::format(" and {} more", solved.culprits.size() - 12);
  const bool deadlock = solved.message.find("cycle") != std::string::npos;
  options.notes.push_back(fmt::format("no plan ({}): {}", to_string(solved.status), solved.message));
  if (!names.empty()) options.notes.push_back((deadlock ? "waiting on each other in a cycle: " : "robots: ") + names);
  if (solved.status == SolveStatus::kNoSchedule && !deadlock) {
    options.failures.push_back({solved.culprits.size() == 2 ? name(solved.culprits[0]) + " / " + name(solved.culprits[1])
                                                            : std::string("here"),
                                solved.where});
  }
  if (deadlock) {
    // The conflict zones among the robots of the cycle: where their orders wait on each other.
    std::vector<char> in(scenario.robots.size(), 0);
    for (std::size_t r : solved.culprits) in[r] = 1;
    for (const ConflictZone& z : solved.schedule.zones) {
      if (options.failures.size() >= 16) break;
      if (in[z.i] && in[z.j]) options.failures.push_back({name(z.i) + " / " + name(z.j), z.point});
    }
  }
  for (const Violation& v : solved.verification.violations) {
    if (options.failures.size() >= 16) break;
    std::string who;
    for (const std::string& r : v.robots) who += (who.empty() ? "" : " / ") + r;
    options.failures.push_back({fmt::format("{} t={:.2f}", who, v.time), v.where});
    for (const std::string& r : v.robots) options.highlight.push_back(r);
    if (options.notes.size() < 6) options.notes.push_back(v.message);
  }
  const std::string svg = render_plan_svg(plan, options);
  if (!files.map.empty()) {
    if (files.png) out.stage(png_beside(files.map), svg_to_png(svg));
    out.stage(files.map, svg);
  }
  if (!files.html.empty()) out.stage(files.html, render_failure_html(svg, title, options.notes));
}

}  // namespace cpsm::cli
