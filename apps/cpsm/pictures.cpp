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

std::vector<std::string> write_pictures(const PlanFile& plan, const ProjectDiagram& project,
                                        const PictureFiles& files, std::optional<double> safe_time,
                                        const std::string& title) {
  std::vector<std::string> written;
  auto write_svg = [&](const std::string& path, const std::string& svg) {
    if (path.empty() || svg.empty()) return;
    write_file_atomically(path, svg);
    written.push_back(path);
    if (files.png) {
      const std::filesystem::path png = std::filesystem::path(path).replace_extension(".png");
      write_file_atomically(png.string(), svg_to_png(svg));
      written.push_back(png.string());
    }
  };
  std::vector<std::string> names;
  for (const PlanRobot& r : plan.robots) names.push_back(r.name);
  SvgOptions map;
  map.title = title;
  for (const ProjectNode& n : project.nodes) {
    if (n.robots.size() > 1) map.labels.push_back({n.name, n.where});
  }
  write_svg(files.map, render_plan_svg(plan, map));
  write_svg(files.sweep, render_sweep_svg(plan));
  write_svg(files.project, render_project_svg(project, names));
  ScheduleChartOptions chart;
  chart.safe_time = safe_time;
  write_svg(files.schedule, render_schedule_svg(plan, project, chart));
  if (!files.html.empty()) {
    write_file_atomically(files.html, render_animation_html(plan, project, title));
    written.push_back(files.html);
  }
  return written;
}

}  // namespace cpsm::cli
