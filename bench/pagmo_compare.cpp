// The optimiser alone: cpsm's PSO against pagmo2's pso on exactly the same problem (the paper's
// path encoding for one m: PsoPathProblem's bounds and eq. 5 fitness with cpsm's penalty), the
// same budget (100 particles, 500 iterations = 50,100 evaluations) and one core, over 20 seeds.
// Rows: final fitness (feasible lengths are the path length; infeasible ones score above the
// problem's bound), evaluations, seconds.
//   build/bench/pagmo_compare [seeds]
#include <cpsm/plan/pso_planner.hpp>
#include <fmt/format.h>
#include <pagmo/algorithms/pso.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>

#include <chrono>
#include <iostream>
#include <memory>

#include "scenes.hpp"

using namespace cpsm;

namespace {

/// pagmo's user-defined problem around cpsm's.
struct PathUdp {
  std::shared_ptr<const PsoPathProblem> problem;
  pagmo::vector_double fitness(const pagmo::vector_double& x) const { return {problem->evaluate(x)}; }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    return {problem->bounds().lower, problem->bounds().upper};
  }
  std::string get_name() const { return "cpsm path (eq. 5 with penalty)"; }
};

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 20;
  const int particles = 100, iterations = 500, m = 10;
  std::cout << "scene,m,optimizer,seed,fitness,feasible,evaluations,seconds\n";
  for (const int scene : {1, 2, 3, 15}) {
    const Scenario s = scenes::random_cluttered_scene(scene);
    const Environment env(s.workspace, 0.0);
    auto problem = std::make_shared<const PsoPathProblem>(env, s.robots[0].start, s.robots[0].goal, m, 10.0);
    if (!problem->representable()) continue;
    for (int seed = 1; seed <= seeds; ++seed) {
      auto row = [&](const std::string& name, double fitness, long long evals, double seconds) {
        std::cout << fmt::format("{},{},{},{},{:.6f},{},{},{:.6f}\n", scene, m, name, seed, fitness,
                                 fitness < problem->infeasible_above() ? 1 : 0, evals, seconds);
        std::cout.flush();
      };
      // cpsm, plain: uniform start, no restarts, the full budget (no early stop).
      {
        PsoParams p;
        p.particles = particles;
        p.iterations = iterations;
        p.restart_stall_iterations = 0;
        p.stall_iterations = iterations;
        p.seed = seed;
        const auto t0 = std::chrono::steady_clock::now();
        const PsoResult r = minimize_pso(problem->fitness(), problem->bounds(), p);
        row("cpsm-pso-plain", r.best_fitness, r.evaluations,
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      }
      // cpsm as its planner runs it: sampled starting paths and restarts (the same budget).
      {
        PsoParams p;
        p.particles = particles;
        p.iterations = iterations;
        p.stall_iterations = iterations;
        p.seed = seed;
        const auto t0 = std::chrono::steady_clock::now();
        const PsoResult r = minimize_pso(problem->fitness(), problem->bounds(), p, {}, {}, problem->sampler());
        row("cpsm-pso-planner", r.best_fitness, r.evaluations,
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      }
      // pagmo2: its default (constriction, lbest) and the same update as cpsm's (inertia
      // 0.7298, c1 = c2 = 1.49618, global best).
      for (const auto& [name, algo] :
           {std::pair{"pagmo-pso-default", pagmo::pso(iterations, 0.7298, 2.05, 2.05, 0.5, 5u, 2u, 4u, false, seed)},
            std::pair{"pagmo-pso-gbest", pagmo::pso(iterations, 0.7298, 1.49618, 1.49618, 0.5, 1u, 1u, 4u, false, seed)}}) {
        const auto t0 = std::chrono::steady_clock::now();
        pagmo::problem prob{PathUdp{problem}};
        pagmo::population pop{prob, static_cast<pagmo::population::size_type>(particles), static_cast<unsigned>(seed)};
        pagmo::algorithm a{algo};
        pop = a.evolve(pop);
        row(name, pop.champion_f()[0], static_cast<long long>(pop.get_problem().get_fevals()),
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      }
    }
  }
  return 0;
}
