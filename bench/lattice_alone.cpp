// The lattice planner alone (no roadmaps, no improvement): its first plan's time and figures
// per scenario and planner seed, as CSV. A scenario is a YAML file, or `tests-maze:N`, the
// tests' perfect 128 x 128 maze N with 100 robots (scenes::mapf_scene); `--portfolio K` races
// K repairs (lattice::Params::maze_portfolio), `--growth G` sets maze_growth, `--no-delayed`,
// `--no-bound` and `--no-cutoff` turn maze_delayed, maze_bound and repair_cutoff off, `--limit S`
// stops each plan after S seconds. The work columns count the repair's search expansions (and
// its collision counts' robot-steps / 32), the whole and its first pass: a clock that does not
// depend on the machine. The maze figures of docs/BENCHMARKS.md §7 come from it ("the 72
// runs", "the 168 runs"; the portfolio table):
//   for m in $(seq 1 48); do python3 bench/probes.py maze 100 $m > m$m.yaml; done
//   build/bench/lattice_alone m{1..48}.yaml -- 1 2; build/bench/lattice_alone tests-maze:{1..24} -- 1 2 3
//   build/bench/lattice_alone --portfolio 2 tests-maze:{1..24}
#include <cpsm/scenario/scenario.hpp>
#include <fmt/format.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "plan/lattice.hpp"
#include "scenes.hpp"

int main(int argc, char** argv) {
  std::vector<std::string> files;
  std::vector<std::uint64_t> seeds;
  bool after_dashes = false;
  int portfolio = 1;
  double limit = 1e9;  // (none)
  int growth = cpsm::lattice::Params{}.maze_growth;
  bool delayed = true;
  bool bound = true;
  bool cutoff = true;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--portfolio" && k + 1 < argc) {
      portfolio = std::atoi(argv[++k]);
    } else if (a == "--limit" && k + 1 < argc) {
      limit = std::atof(argv[++k]);
    } else if (a == "--growth" && k + 1 < argc) {
      growth = std::atoi(argv[++k]);
    } else if (a == "--no-delayed") {
      delayed = false;
    } else if (a == "--no-bound") {
      bound = false;
    } else if (a == "--no-cutoff") {
      cutoff = false;
    } else if (a == "--") {
      after_dashes = true;
    } else if (after_dashes) {
      seeds.push_back(std::strtoull(a.c_str(), nullptr, 10));
    } else {
      files.push_back(a);
    }
  }
  if (files.empty()) {
    std::cerr << "usage: lattice_alone [--portfolio K] [--limit SECONDS] [--growth G] [--no-delayed] [--no-bound] [--no-cutoff] SCENARIO.yaml|tests-maze:N... [-- SEED...]   (default seed 1)\n";
    return 2;
  }
  if (seeds.empty()) seeds.push_back(1);
  std::cout << "scenario,seed,seconds,outcome,steps,sum,neighbourhoods,first_collisions,work,first_work\n";
  try {
    for (const std::string& file : files) {
      const std::string tests_maze = "tests-maze:";
      cpsm::Scenario scenario;
      if (file.rfind(tests_maze, 0) == 0) {
        cpsm::scenes::MapfParams mp;
        mp.robots = 100;
        mp.seed = std::strtoull(file.c_str() + tests_maze.size(), nullptr, 10);
        scenario = cpsm::scenes::mapf_scene(cpsm::scenes::MapFamily::kMaze, mp);
      } else {
        scenario = cpsm::load_scenario(file);
      }
      for (const std::uint64_t seed : seeds) {
        cpsm::lattice::Params p;
        p.lns_iterations = 0;
        p.seed = seed;
        p.maze_portfolio = portfolio;
        p.maze_growth = growth;
        p.maze_delayed = delayed;
        p.maze_bound = bound;
        p.repair_cutoff = cutoff;
        const auto t0 = std::chrono::steady_clock::now();
        const cpsm::lattice::Result r = cpsm::lattice::plan_pibt(scenario, p, cpsm::Termination::after_seconds(limit));
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::cout << fmt::format("{},{},{:.3f},{},{},{},{},{},{},{}\n", file, seed, seconds,
                                 r.outcome == cpsm::lattice::Outcome::kSolved ? "solved" : "not solved", r.repair_steps,
                                 r.repair_sum, r.repair_iterations, r.repair_first_collisions, r.repair_work,
                                 r.repair_first_work)
                  << std::flush;
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "lattice_alone: " << e.what() << "\n";
    return 1;
  }
}
