#include "commands.hpp"

#include <cpsm/render/animation.hpp>
#include <cpsm/render/charts.hpp>
#include <cpsm/render/png.hpp>
#include <cpsm/render/svg.hpp>

#include <filesystem>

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
                    const PictureFiles& files, std::optional<double> safe_time, const std::string& title) {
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
  for (const ProjectNode& n : project.nodes) {
    if (n.robots.size() > 1) map.labels.push_back({n.name, n.where});
  }
  stage_svg(files.map, [&] { return render_plan_svg(plan, map); });
  stage_svg(files.sweep, [&] { return render_sweep_svg(plan); });
  stage_svg(files.project, [&] { return render_project_svg(project, names); });
  ScheduleChartOptions chart;
  chart.safe_time = safe_time;
  stage_svg(files.schedule, [&] { return render_schedule_svg(plan, project, chart); });
  if (!files.html.empty()) out.stage(files.html, render_animation_html(plan, project, title));
}

}  // namespace cpsm::cli
