"""cpsm: collision-free paths and schedules for teams of robots in a 2D plane with obstacles.

Paths by Particle Swarm Optimization or the exact visibility planner, schedules by the Critical
Path Schedule Method (and a space-time planner where robots must make room for each other),
every plan checked by a continuous-time verifier.

    import cpsm
    plan = cpsm.solve("examples/paper.yaml")        # a file, or cpsm.scenario({...})
    print(plan.makespan, plan.arrival_times)         # NumPy arrays for paths and trajectories
    assert plan.verification.ok
    plan.save("plan.json")                           # the same bytes `cpsm solve` writes

The formats are those of the command-line tool (docs/FORMATS.md).
"""

import json as _json
import os as _os

from . import _cpsm

__version__ = _cpsm.__version__

Robot = _cpsm.Robot
Scenario = _cpsm.Scenario
VerifyReport = _cpsm.VerifyReport
SimulationResult = _cpsm.SimulationResult


class ScenarioError(ValueError):
    """Bad scenario input: names the file, the field (``robots[2].start``) and the line."""

    def __init__(self, message, file="", field="", line=0):
        super().__init__(message)
        self.file = file
        self.field = field
        self.line = line


class PlanFormatError(ValueError):
    """A plan file that is not well-formed; the message names the file and the field."""


class SolveError(RuntimeError):
    """No plan: ``status`` is "no path", "no schedule", "timeout" or "unverified"; ``robots``
    names the robots concerned, ``where`` the place, ``phase`` the phase the time limit cut."""

    def __init__(self, result, names):
        self.status = result.status
        self.robots = [names[i] for i in result.culprits]
        self.where = result.where
        self.phase = result.cut_phase
        self.result = result
        text = f"{result.status}: {result.message}"
        if self.robots:
            text += f" (robots {', '.join(self.robots)} near ({self.where[0]:.2f}, {self.where[1]:.2f}))"
        super().__init__(text)


_cpsm._set_errors(ScenarioError, PlanFormatError)


def load_scenario(path):
    """Reads a scenario file (YAML or JSON); raises ScenarioError on bad input."""
    return _cpsm.load_scenario(_os.fspath(path))


def load_scen(path, agents=0, radius=None, cell_size=1.0, map=""):
    """A scenario from a MovingAI .scen file: its first ``agents`` agents (0: all) on its map
    (beside it, or ``map``), discs of ``radius`` (default 0.4 cell) at their cells' centres.
    A scenario file's ``map:`` entry (ROS map_server or MovingAI maps) is read by
    load_scenario itself."""
    return _cpsm.scenario_from_scen(_os.fspath(path), agents, radius, cell_size, _os.fspath(map))


def scenario_yaml(s, comment=""):
    """The scenario as YAML in the scenario format (for a user to edit)."""
    return _cpsm.scenario_to_yaml(_as_scenario(s), comment)


def scenario(data=None, **fields):
    """A scenario from Python objects, in the layout of the scenario format: a dict (or keyword
    arguments) with ``bounds``, ``obstacles``, ``robots``, ``planner``, ``schedule``... Checked
    as a file is; raises ScenarioError naming the field."""
    content = dict(data or {}, **fields)
    return _cpsm.parse_scenario(_json.dumps(content, indent=1), "<python>")


def _as_scenario(s):
    if isinstance(s, Scenario):
        return s
    if isinstance(s, dict):
        return scenario(s)
    return load_scenario(s)


class Plan:
    """A timed plan: per robot a path and a trajectory, the schedule's project diagram, and
    (for a plan from solve) the verifier's report and how it was made."""

    def __init__(self, plan_file, result=None):
        self._plan = plan_file
        self._result = result
        self._verification = result.verification if result is not None else None

    @property
    def names(self):
        """The robots' names, in plan order."""
        return self._plan.names

    @property
    def paths(self):
        """Per robot, its path as an (k, 2) array of x, y."""
        return self._plan.paths

    @property
    def trajectories(self):
        """Per robot, its timed trajectory as an (k, 3) array of t, x, y (linear between knots)."""
        return self._plan.trajectories

    @property
    def arrival_times(self):
        return self._plan.arrival_times

    @property
    def lengths(self):
        return self._plan.lengths

    @property
    def radii(self):
        return self._plan.radii

    @property
    def makespan(self):
        return self._plan.makespan

    @property
    def sum_of_arrival_times(self):
        return float(self._plan.arrival_times.sum())

    @property
    def schedule(self):
        """How the timing was made: "cpsm", "cpsm-nodes", "space-time", ..."""
        return self._plan.schedule

    @property
    def safe_time(self):
        return self._plan.safe_time

    @property
    def project(self):
        """The project diagram (the paper's Tables II-IV) as a dict: nodes with ET and LT,
        activities with TF and MLT, the critical path, the passing order at every zone."""
        return self._plan.project

    @property
    def verification(self):
        """The continuous-time verifier's report (computed on first use for a loaded plan)."""
        if self._verification is None:
            self._verification = verify(self)
        return self._verification

    @property
    def phases(self):
        """What each phase of the solve did and how long it took (a plan from solve only)."""
        return self._result.phases if self._result is not None else []

    @property
    def method(self):
        return self._result.method if self._result is not None else self._plan.schedule

    def to_json(self):
        """The plan format's text."""
        return self._plan.to_json()

    def save(self, path):
        """Writes the plan file (exclusive temporary, flushed, renamed into place)."""
        self._plan.save(_os.fspath(path))

    def __repr__(self):
        return f"<cpsm.Plan {len(self.names)} robot(s), makespan {self.makespan:.3f}>"


def _plan_file(plan):
    if isinstance(plan, Plan):
        return plan._plan
    if isinstance(plan, _cpsm.PlanFile):
        return plan
    return _cpsm.load_plan(_os.fspath(plan))


def solve(scenario, *, check=True, **overrides):
    """Plans and schedules every robot of ``scenario`` (a Scenario, a dict or a file path) with
    the scenario's own settings, overridden by keywords: planner ("auto", "pso", "visibility"),
    method ("auto", "cpsm", "space-time"), conflicts ("continuous", "nodes"), particles,
    iterations, m_min, m_max, seed, time_limit, safe_time, repair, threads, allow_collisions
    (the paper's node model may collide between nodes: such a plan is returned, marked
    ``collision_free`` False, only with allow_collisions=True; otherwise SolveError "collides").

    Returns a Plan. Without a plan it raises SolveError (with ``check=False`` it returns the
    raw result instead, whose ``status`` says why). The GIL is released while planning."""
    s = _as_scenario(scenario)
    result = _cpsm.solve(s, **overrides)
    if result.status != "solved":
        if check:
            raise SolveError(result, [r.name for r in s.robots])
        return result
    return Plan(result.plan, result)


def load_plan(path):
    """Reads a plan file strictly; raises PlanFormatError naming the field."""
    return Plan(_cpsm.load_plan(_os.fspath(path)))


def plan_from_json(text, source="<python>"):
    return Plan(_cpsm.plan_from_json(text, source))


def verify(plan):
    """The continuous-time check of a plan (a Plan or a plan file's path): a VerifyReport."""
    return _cpsm.verify(_plan_file(plan))


def simulate(plan, delays=(), random=0, seed=1, max_delay=0.2):
    """Executes a plan with delayed robots, each waiting for the passing orders: ``delays`` as
    "r2:15@40" (r2 stops for 15 at time 40), or ``random`` delays drawn from ``seed``. The
    result's ``executed`` is the executed plan (a Plan)."""
    result = _cpsm.simulate(_plan_file(plan), list(delays), random, seed, max_delay)
    return result


def executed_plan(result):
    """The executed plan of a simulation as a Plan."""
    return Plan(result.executed)


def render(plan, kind="map", width=1000, scale=0, png=False):
    """A picture of a plan: kind "map" (SVG), "sweep" (length against m), "project" (Fig. 7),
    "schedule" (Gantt chart) or "html" (the animation). The map is ``width`` pixels wide, its
    scale chosen to fit (or ``scale`` pixels per world unit where given). ``png=True`` gives
    PNG bytes for the SVG kinds."""
    text = _cpsm.render(_plan_file(plan), kind, width, scale)
    if png:
        if kind == "html":
            raise ValueError("png: the animation is HTML, not a picture")
        return _cpsm.svg_to_png(text)
    return text
