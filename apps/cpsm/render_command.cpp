#include "commands.hpp"

#include <filesystem>
#include <fmt/format.h>
#include <iostream>
#include <nlohmann/json.hpp>

namespace cpsm::cli {

int run_render(const RenderArgs& args) {
  if (args.prefix.find_first_of("/\\") != std::string::npos || args.prefix == "." || args.prefix == "..") {
    return fail_input(fmt::format("--prefix {}: a file name stem, not a path (--out-dir names the directory)", args.prefix));
  }
  PlanFile plan;
  if (!read_followable_plan(args.plan, plan, /*refuse_collisions=*/false)) return 2;
  const std::filesystem::path source(args.plan);
  const std::filesystem::path dir = args.out_dir.empty() ? source.parent_path() : std::filesystem::path(args.out_dir);
  const std::string stem = args.prefix.empty() ? source.stem().string() : args.prefix;
  std::error_code ec;
  if (!dir.empty()) std::filesystem::create_directories(dir, ec);
  if (ec) return fail_input(fmt::format("--out-dir {}: {}", dir.string(), ec.message()));
  PictureFiles files = PictureFiles::beside((dir / (stem + "-map.svg")).string());
  files.sweep = (dir / (stem + "-sweep.svg")).string();
  files.project = (dir / (stem + "-project.svg")).string();
  files.schedule = (dir / (stem + "-schedule.svg")).string();
  files.html = (dir / (stem + ".html")).string();
  files.png = args.png;
  OutputSet outputs({args.plan});
  try {
    reserve_pictures(outputs, files, args.out_dir.empty() ? "render" : "--out-dir");
  } catch (const OutputError& e) {
    return fail_input(e.what());
  }
  std::vector<std::string> written;
  try {
    stage_pictures(outputs, plan, build_project(plan), files, args.safe_time ? args.safe_time : plan.safe_time,
                   source.filename().string(), args.width);
    written = outputs.commit();
  } catch (const std::exception& e) {
    std::cerr << "cpsm: " << e.what() << "\n";
    return 1;
  }
  if (args.output.json) {
    std::cout << nlohmann::json{{"plan", args.plan}, {"written", written}}.dump(2) << "\n";
  } else if (!args.output.quiet) {
    for (const std::string& f : written) std::cout << "wrote " << f << "\n";
  }
  return 0;
}

}  // namespace cpsm::cli
