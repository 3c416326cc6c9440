// cpsm's Python bindings (pybind11): the native half of the `cpsm` package; cpsm/__init__.py
// is the interface users call. Planning releases the GIL; bad input raises the package's
// ScenarioError / PlanFormatError with the file, field and line.
#include <cpsm/geometry/limits.hpp>
#include <cpsm/io/output.hpp>
#include <cpsm/io/plan_file.hpp>
#include <cpsm/render/animation.hpp>
#include <cpsm/render/charts.hpp>
#include <cpsm/render/png.hpp>
#include <cpsm/render/svg.hpp>
#include <cpsm/scenario/scenario.hpp>
#include <cpsm/schedule/project.hpp>
#include <cpsm/sim/simulate.hpp>
#include <cpsm/scenario/map_import.hpp>
#include <cpsm/solve.hpp>
#include <cpsm/verify/verify.hpp>
#include <cpsm/version.hpp>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <fmt/format.h>
#include <optional>
#include <tbb/global_control.h>

namespace py = pybind11;
using namespace cpsm;

namespace {

/// The package's exception classes (defined in Python, handed over by _set_errors).
py::object scenario_error_class, plan_error_class;

py::array_t<double> points_array(const std::vector<Vec2>& points) {
  py::array_t<double> a({static_cast<py::ssize_t>(points.size()), py::ssize_t{2}});
  auto m = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < points.size(); ++i) {
    m(i, 0) = points[i].x;
    m(i, 1) = points[i].y;
  }
  return a;
}

py::array_t<double> trajectory_array(const Trajectory& trajectory) {
  py::array_t<double> a({static_cast<py::ssize_t>(trajectory.size()), py::ssize_t{3}});
  auto m = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    m(i, 0) = trajectory[i].t;
    m(i, 1) = trajectory[i].p.x;
    m(i, 2) = trajectory[i].p.y;
  }
  return a;
}

py::array_t<double> values_array(const std::vector<double>& values) {
  py::array_t<double> a(static_cast<py::ssize_t>(values.size()));
  auto m = a.mutable_unchecked<1>();
  for (std::size_t i = 0; i < values.size(); ++i) m(i) = values[i];
  return a;
}

py::tuple xy(Vec2 p) { return py::make_tuple(p.x, p.y); }

py::dict project_dict(const PlanProject& p) {
  py::list nodes, activities, passing, orders;
  for (const PlanProject::Node& v : p.nodes) {
    nodes.append(py::dict(py::arg("name") = v.name, py::arg("at") = xy(v.at), py::arg("robots") = v.robots,
                          py::arg("ET") = v.et, py::arg("LT") = v.lt, py::arg("place") = v.place));
  }
  for (const PlanProject::Activity& a : p.activities) {
    activities.append(py::dict(py::arg("robot") = a.robot, py::arg("from") = a.from, py::arg("to") = a.to,
                               py::arg("duration") = a.duration, py::arg("TF") = a.total_float,
                               py::arg("MLT_from") = a.mlt_from, py::arg("wait") = a.wait));
  }
  for (const PlanProject::Order& o : p.orders) {
    orders.append(py::dict(py::arg("from") = o.from, py::arg("to") = o.to, py::arg("lag") = o.lag));
  }
  for (const PlanProject::Passing& q : p.passing) {
    passing.append(py::dict(py::arg("robots") = py::make_tuple(q.robots[0], q.robots[1]), py::arg("at") = xy(q.at),
                            py::arg("times") = py::make_tuple(q.times[0], q.times[1]), py::arg("forced") = q.forced));
  }
  return py::dict(py::arg("nodes") = nodes, py::arg("activities") = activities,
                  py::arg("critical_path") = p.critical_path, py::arg("critical_robot") = p.critical_robot,
                  py::arg("project_time") = p.project_time, py::arg("case5_corrected") = p.case5_corrected,
                  py::arg("passing") = passing, py::arg("kind") = p.kind, py::arg("orders") = orders);
}

py::dict violation_dict(const Violation& v) {
  return py::dict(py::arg("kind") = to_string(v.kind), py::arg("robots") = v.robots, py::arg("time") = v.time,
                  py::arg("where") = xy(v.where), py::arg("amount") = v.amount, py::arg("message") = v.message);
}

/// One solve with the scenario's own settings and the caller's overrides (names as in the
/// scenario format); the GIL is released while it runs.
SolveResult solve_with(const Scenario& scenario, std::optional<std::string> planner, std::optional<std::string> method,
                       std::optional<std::string> conflicts, SolveOverrides o, std::optional<int> threads) {
  if (planner) {
    o.planner = planner_method_from_string(*planner);
    if (!o.planner) throw py::value_error("planner: expected auto, pso or visibility, not '" + *planner + "'");
  }
  if (method) {
    o.method = coordination_method_from_string(*method);
    if (!o.method) throw py::value_error("method: expected auto, cpsm or space-time, not '" + *method + "'");
  }
  if (conflicts) {
    if (*conflicts != "continuous" && *conflicts != "nodes") {
      throw py::value_error("conflicts: expected continuous or nodes, not '" + *conflicts + "'");
    }
    o.conflicts = *conflicts == "nodes" ? ConflictModel::kNodes : ConflictModel::kContinuous;
  }
  if (threads && (*threads < 1 || *threads > limits::kMaxThreads)) {
    throw py::value_error(fmt::format("threads: expected a count in [1, {}]", limits::kMaxThreads));
  }
  const SolveOptions options = SolveOptions::from(scenario, o);
  py::gil_scoped_release release;
  std::optional<tbb::global_control> limit;
  if (threads) limit.emplace(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(*threads));
  return solve(scenario, options);
}

/// A plan no robot can follow is not simulated or drawn (as `cpsm simulate` and `cpsm render`
/// refuse it): PlanFormatError naming the violation.
void require_followable(const PlanFile& plan) {
  const VerifyReport report = verify_plan(plan);
  if (const Violation* v = report.first_impossible()) {
    throw PlanFormatError(fmt::format("plan: no robot can follow this plan: {}", v->message));
  }
}

}  // namespace

PYBIND11_MODULE(_cpsm, m) {
  m.doc() = "cpsm's native module; use the cpsm package";
  m.attr("__version__") = kVersion;

  m.def("_set_errors", [](py::object scenario_error, py::object plan_error) {
    scenario_error_class = std::move(scenario_error);
    plan_error_class = std::move(plan_error);
  });
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ScenarioError& e) {
      if (!scenario_error_class) throw;
      py::object err = scenario_error_class(e.what(), e.file(), e.field(), e.line());
      PyErr_SetObject(scenario_error_class.ptr(), err.ptr());
    } catch (const PlanFormatError& e) {
      if (!plan_error_class) throw;
      PyErr_SetObject(plan_error_class.ptr(), plan_error_class(e.what()).ptr());
    } catch (const OutputError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    }
  });
  // The module is torn down before the interpreter's objects: drop the references first.
  m.add_object("_cleanup", py::capsule([] {
    scenario_error_class = py::object();
    plan_error_class = py::object();
  }));

  py::class_<Robot>(m, "Robot")
      .def_readonly("name", &Robot::name)
      .def_property_readonly("start", [](const Robot& r) { return xy(r.start); })
      .def_property_readonly("goal", [](const Robot& r) { return xy(r.goal); })
      .def_readonly("radius", &Robot::radius)
      .def_readonly("max_speed", &Robot::max_speed)
      .def_readonly("max_accel", &Robot::max_accel)
      .def("__repr__", [](const Robot& r) { return "<cpsm.Robot " + r.name + ">"; });

  py::class_<Scenario>(m, "Scenario")
      .def_readonly("robots", &Scenario::robots)
      .def_readonly("source", &Scenario::source)
      .def_property_readonly("bounds", [](const Scenario& s) {
        const Box& b = s.workspace.bounds;
        return py::make_tuple(b.min.x, b.min.y, b.max.x, b.max.y);
      })
      .def_property_readonly("obstacle_count", [](const Scenario& s) { return s.workspace.obstacles.size(); })
      .def("__repr__", [](const Scenario& s) {
        return "<cpsm.Scenario " + s.source + ": " + std::to_string(s.robots.size()) + " robot(s)>";
      });
  m.def("load_scenario", &load_scenario, py::arg("path"));
  m.def("parse_scenario", &parse_scenario, py::arg("text"), py::arg("source") = "<python>");
  m.def(
      "scenario_from_scen",
      [](const std::string& path, std::size_t agents, std::optional<double> radius, double cell_size,
         const std::string& map) {
        ScenImportOptions o;
        o.agents = agents;
        o.radius = radius;
        o.cell_size = cell_size;
        o.map_path = map;
        return scenario_from_scen(path, o);
      },
      py::arg("path"), py::arg("agents") = 0, py::arg("radius") = py::none(), py::arg("cell_size") = 1.0,
      py::arg("map") = "");
  m.def("scenario_to_yaml", &scenario_to_yaml, py::arg("scenario"), py::arg("comment") = "");

  py::class_<PlanFile>(m, "PlanFile")
      .def_property_readonly("names", [](const PlanFile& p) {
        std::vector<std::string> names;
        for (const PlanRobot& r : p.robots) names.push_back(r.name);
        return names;
      })
      .def_property_readonly("paths", [](const PlanFile& p) {
        py::list out;
        for (const PlanRobot& r : p.robots) out.append(points_array(r.path));
        return out;
      })
      .def_property_readonly("trajectories", [](const PlanFile& p) {
        py::list out;
        for (const PlanRobot& r : p.robots) out.append(trajectory_array(r.trajectory));
        return out;
      })
      .def_property_readonly("arrival_times", [](const PlanFile& p) {
        std::vector<double> t;
        for (const PlanRobot& r : p.robots) t.push_back(r.trajectory.empty() ? 0.0 : r.trajectory.back().t);
        return values_array(t);
      })
      .def_property_readonly("radii", [](const PlanFile& p) {
        std::vector<double> v;
        for (const PlanRobot& r : p.robots) v.push_back(r.radius);
        return values_array(v);
      })
      .def_property_readonly("lengths", [](const PlanFile& p) {
        std::vector<double> v;
        for (const PlanRobot& r : p.robots) v.push_back(r.length);
        return values_array(v);
      })
      .def_readonly("makespan", &PlanFile::makespan)
      .def_readonly("schedule", &PlanFile::schedule)
      .def_readonly("schedule_note", &PlanFile::schedule_note)
      .def_readonly("safe_time", &PlanFile::safe_time)
      .def_readonly("seed", &PlanFile::seed)
      .def_readonly("collision_free", &PlanFile::collision_free)
      .def_readonly("cpsm_version", &PlanFile::cpsm_version)
      .def_property_readonly("project",
                             [](const PlanFile& p) -> py::object {
                               if (!p.project) return py::none();
                               return project_dict(*p.project);
                             })
      .def("to_json", &plan_to_json)
      .def("save", [](const PlanFile& p, const std::string& path) { save_plan(p, path); }, py::arg("path"));
  m.def("load_plan", &load_plan, py::arg("path"));
  m.def("plan_from_json", &plan_from_json, py::arg("text"), py::arg("source") = "<python>");

  py::class_<VerifyReport>(m, "VerifyReport")
      .def_property_readonly("ok", &VerifyReport::ok)
      .def_property_readonly("violations", [](const VerifyReport& r) {
        py::list out;
        for (const Violation& v : r.violations) out.append(violation_dict(v));
        return out;
      })
      .def_property_readonly("closest_pair",
                             [](const VerifyReport& r) -> py::object {
                               if (!r.closest_pair) return py::none();
                               return py::dict(py::arg("robots") = py::make_tuple(r.closest_pair->a, r.closest_pair->b),
                                               py::arg("gap") = r.closest_pair->gap, py::arg("time") = r.closest_pair->time);
                             })
      .def_readonly("min_obstacle_clearance", &VerifyReport::min_obstacle_clearance)
      .def_readonly("min_obstacle_robot", &VerifyReport::min_obstacle_robot)
      .def_readonly("min_boundary_clearance", &VerifyReport::min_boundary_clearance)
      .def_property_readonly("arrival_times", [](const VerifyReport& r) { return values_array(r.arrival); })
      .def_readonly("makespan", &VerifyReport::makespan)
      .def_readonly("tolerance", &VerifyReport::tolerance);
  m.def(
      "verify",
      [](const PlanFile& plan) {
        py::gil_scoped_release release;
        return verify_plan(plan);
      },
      py::arg("plan"));

  py::class_<SolveResult>(m, "SolveResult")
      .def_property_readonly("status", [](const SolveResult& r) { return std::string(to_string(r.status)); })
      .def_readonly("message", &SolveResult::message)
      .def_readonly("method", &SolveResult::method)
      .def_readonly("method_note", &SolveResult::method_note)
      .def_readonly("trajectory_method", &SolveResult::trajectory_method)
      .def_readonly("culprits", &SolveResult::culprits)
      .def_property_readonly("where", [](const SolveResult& r) { return xy(r.where); })
      .def_readonly("cut_phase", &SolveResult::cut_phase)
      .def_readonly("plan", &SolveResult::plan)
      .def_readonly("verification", &SolveResult::verification)
      .def_property_readonly("phases", [](const SolveResult& r) {
        py::list out;
        for (const PhaseReport& p : r.phases) {
          out.append(py::dict(py::arg("phase") = p.name, py::arg("seconds") = p.seconds, py::arg("done") = p.done,
                              py::arg("total") = p.total, py::arg("cut") = p.cut));
        }
        return out;
      })
      .def_property_readonly("repairs", [](const SolveResult& r) {
        py::list out;
        for (const Repair& x : r.repairs) {
          out.append(py::dict(py::arg("robot") = x.robot, py::arg("around") = x.around,
                              py::arg("old_length") = x.old_length, py::arg("new_length") = x.new_length));
        }
        return out;
      });
  m.def(
      "solve",
      [](const Scenario& scenario, std::optional<std::string> planner, std::optional<std::string> method,
         std::optional<std::string> conflicts, std::optional<int> particles, std::optional<int> iterations,
         std::optional<int> m_min, std::optional<int> m_max, std::optional<std::uint64_t> seed,
         std::optional<double> time_limit, std::optional<double> safe_time, std::optional<bool> repair,
         std::optional<bool> allow_collisions, std::optional<int> threads) {
        try {
          SolveOverrides o;
          o.particles = particles;
          o.iterations = iterations;
          o.m_min = m_min;
          o.m_max = m_max;
          o.seed = seed;
          o.time_limit = time_limit;
          o.safe_time = safe_time;
          o.repair = repair;
          o.allow_collisions = allow_collisions;
          return solve_with(scenario, planner, method, conflicts, o, threads);
        } catch (const std::invalid_argument& e) {
          throw py::value_error(e.what());
        }
      },
      py::arg("scenario"), py::kw_only(), py::arg("planner") = py::none(), py::arg("method") = py::none(),
      py::arg("conflicts") = py::none(), py::arg("particles") = py::none(), py::arg("iterations") = py::none(),
      py::arg("m_min") = py::none(), py::arg("m_max") = py::none(), py::arg("seed") = py::none(),
      py::arg("time_limit") = py::none(), py::arg("safe_time") = py::none(), py::arg("repair") = py::none(),
      py::arg("allow_collisions") = py::none(), py::arg("threads") = py::none());

  py::class_<SimulationResult>(m, "SimulationResult")
      .def_property_readonly("status", [](const SimulationResult& r) { return std::string(to_string(r.status)); })
      .def_readonly("executed", &SimulationResult::executed)
      .def_property_readonly("planned_arrival_times", [](const SimulationResult& r) { return values_array(r.planned_arrival); })
      .def_property_readonly("arrival_times", [](const SimulationResult& r) { return values_array(r.arrival); })
      .def_readonly("planned_makespan", &SimulationResult::planned_makespan)
      .def_readonly("makespan", &SimulationResult::makespan)
      .def_property_readonly("waiting", [](const SimulationResult& r) { return values_array(r.waiting); })
      .def_readonly("message", &SimulationResult::message)
      .def_readonly("culprits", &SimulationResult::culprits);
  m.def(
      "simulate",
      [](const PlanFile& plan, const std::vector<std::string>& delays, int random, std::uint64_t seed, double max_delay) {
        SimulateOptions options;
        try {
          for (const std::string& d : delays) options.delays.push_back(parse_delay(d));
          if (random != 0 || !(max_delay >= limits::kMinDelayFraction && max_delay <= limits::kMaxDelayFraction)) {
            for (const Delay& d : random_delays(plan, random, seed, max_delay)) options.delays.push_back(d);
          }
          if (options.delays.size() > limits::kMaxDelays) {
            throw std::invalid_argument(fmt::format("delays: at most {} delays in one simulation", limits::kMaxDelays));
          }
          require_followable(plan);
          py::gil_scoped_release release;
          return simulate(plan, options);
        } catch (const std::invalid_argument& e) {
          throw py::value_error(e.what());
        }
      },
      py::arg("plan"), py::arg("delays") = std::vector<std::string>{}, py::arg("random") = 0, py::arg("seed") = 1,
      py::arg("max_delay") = 0.2);

  m.def(
      "render",
      [](const PlanFile& plan, const std::string& kind, double width, double scale) -> std::string {
        if (!(width >= limits::kMinPictureWidth && width <= limits::kMaxPictureWidth)) {
          throw py::value_error(fmt::format("width: expected pixels in [{:g}, {:g}]", limits::kMinPictureWidth,
                                            limits::kMaxPictureWidth));
        }
        if (!(scale >= 0 && std::isfinite(scale))) throw py::value_error("scale: expected a finite number >= 0 (0: from width)");
        require_followable(plan);
        if (kind == "map") {
          SvgOptions options;
          options.width = width;
          options.pixels_per_unit = scale;
          return render_plan_svg(plan, options);
        }
        if (kind == "sweep") return render_sweep_svg(plan);
        const ProjectDiagram diagram = build_project(plan);
        if (kind == "project") return render_project_svg(diagram, [&] {
          std::vector<std::string> names;
          for (const PlanRobot& r : plan.robots) names.push_back(r.name);
          return names;
        }());
        if (kind == "schedule") {
          ScheduleChartOptions options;
          options.safe_time = plan.safe_time;
          return render_schedule_svg(plan, diagram, options);
        }
        if (kind == "html") return render_animation_html(plan, diagram);
        throw py::value_error("kind: expected map, sweep, project, schedule or html, not '" + kind + "'");
      },
      py::arg("plan"), py::arg("kind") = "map", py::arg("width") = 1000.0, py::arg("scale") = 0.0);
  m.def(
      "svg_to_png",
      [](const std::string& svg, double scale) { return py::bytes(svg_to_png(svg, scale)); }, py::arg("svg"),
      py::arg("scale") = 1.0);
}
