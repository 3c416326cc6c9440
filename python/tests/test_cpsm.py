"""The Python package against the command-line tool and the formats. Run by ctest (Python.pytest)
and by scripts/consumer_test on the installed package; CPSM_BINARY names the cpsm program and
CPSM_SOURCE_DIR the checkout (both optional)."""

import json
import os
import pathlib
import subprocess
import threading
import time

import numpy as np
import pytest

import cpsm

SOURCE = pathlib.Path(os.environ.get("CPSM_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
PAPER = SOURCE / "examples" / "paper.yaml"
BINARY = os.environ.get("CPSM_BINARY")


def swap_scenario(n=4, radius=1.0, **extra):
    """n robots on a circle, each going to the opposite point (they all meet in the middle)."""
    robots = []
    for k in range(n):
        a = 2 * np.pi * k / n
        start = [50 + 30 * np.cos(a), 50 + 30 * np.sin(a)]
        goal = [50 - 30 * np.cos(a), 50 - 30 * np.sin(a)]
        robots.append({"name": f"c{k}", "start": start, "goal": goal, "radius": radius})
    return cpsm.scenario(dict({"bounds": [0, 0, 100, 100], "robots": robots}, **extra))


def test_version():
    assert cpsm.__version__.count(".") == 2


def test_solve_paper_example():
    plan = cpsm.solve(str(PAPER))
    assert plan.names == ["R1", "R2", "R3"] or len(plan.names) == 3
    assert plan.verification.ok
    assert plan.makespan == pytest.approx(max(plan.arrival_times))
    assert plan.project["critical_path"][0].startswith("S")
    assert plan.schedule == "cpsm"
    assert [p["phase"] for p in plan.phases][0] == "planning"


def test_arrays_are_numpy_and_consistent():
    plan = cpsm.solve(swap_scenario(4))
    assert len(plan.paths) == len(plan.trajectories) == 4
    for path, traj, length in zip(plan.paths, plan.trajectories, plan.lengths):
        assert isinstance(path, np.ndarray) and path.shape[1] == 2 and path.dtype == np.float64
        assert isinstance(traj, np.ndarray) and traj.shape[1] == 3
        assert np.all(np.diff(traj[:, 0]) >= 0)  # time never decreases
        assert np.allclose(traj[0, 1:], path[0]) and np.allclose(traj[-1, 1:], path[-1])
        assert length == pytest.approx(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
    assert isinstance(plan.arrival_times, np.ndarray) and plan.arrival_times.shape == (4,)
    assert plan.sum_of_arrival_times == pytest.approx(plan.arrival_times.sum())


@pytest.mark.skipif(not BINARY, reason="CPSM_BINARY not set")
def test_saved_plan_is_byte_identical_to_the_cli(tmp_path):
    cli = tmp_path / "cli.json"
    subprocess.run([BINARY, "solve", str(PAPER), "--out", str(cli), "--quiet"], check=True)
    mine = tmp_path / "python.json"
    cpsm.solve(str(PAPER)).save(mine)
    assert mine.read_bytes() == cli.read_bytes()
    # A scenario built from Python objects gives the same plan as its file.
    scenario_file = tmp_path / "swap.json"
    data = {"bounds": [0, 0, 100, 100], "robots": [
        {"name": "a", "start": [10, 50], "goal": [90, 50], "radius": 2},
        {"name": "b", "start": [50, 10], "goal": [50, 90], "radius": 2}]}
    scenario_file.write_text(json.dumps(data))
    subprocess.run([BINARY, "solve", str(scenario_file), "--out", str(cli), "--quiet"], check=True)
    assert cpsm.solve(data).to_json().encode() == cli.read_bytes()


def test_save_load_round_trip(tmp_path):
    plan = cpsm.solve(swap_scenario(3))
    path = tmp_path / "plan.json"
    plan.save(path)
    again = cpsm.load_plan(path)
    assert again.to_json() == plan.to_json()
    assert again.project == plan.project
    assert again.verification.ok


def lanes_scenario(**extra):
    """Two robots in lanes of their own, each around an obstacle."""
    return cpsm.scenario(dict({
        "bounds": [0, 0, 100, 100],
        "obstacles": [{"circle": {"center": [50, 22], "radius": 8}}, {"circle": {"center": [50, 78], "radius": 8}}],
        "robots": [{"name": "low", "start": [10, 20], "goal": [90, 20], "radius": 1},
                   {"name": "high", "start": [10, 80], "goal": [90, 80], "radius": 1}]}, **extra))


def test_scenario_settings_are_honoured():
    pso = cpsm.solve(lanes_scenario(planner={"method": "pso", "particles": 20, "iterations": 40, "m": [2, 4]}))
    exact = cpsm.solve(lanes_scenario())
    pso_json = json.loads(pso.to_json())
    assert [r["planner"] for r in pso_json["robots"]] == ["pso", "pso"]
    assert all(r["pso"]["m"] == [2, 3, 4] for r in pso_json["robots"])
    assert [r["planner"] for r in json.loads(exact.to_json())["robots"]] == ["visibility", "visibility"]
    st = cpsm.solve(swap_scenario(4, schedule={"safe_time": 7.5}))
    assert st.safe_time == 7.5
    # An override wins over the scenario's setting.
    assert cpsm.solve(swap_scenario(4, schedule={"safe_time": 7.5}), safe_time=2.0).safe_time == 2.0


def test_verify_catches_a_collision():
    plan = cpsm.solve(swap_scenario(2, radius=3.0))
    data = json.loads(plan.to_json())
    # Both robots driven straight through the centre at the same time: they collide.
    for r in data["robots"]:
        r["path"] = [r["start"], r["goal"]]
        r["trajectory"] = [[0, *r["start"]], [60, *r["goal"]]]
    bad = cpsm.plan_from_json(json.dumps(data))
    report = cpsm.verify(bad)
    assert not report.ok
    assert report.violations[0]["kind"] == "robot overlap" or "overlap" in report.violations[0]["kind"]
    assert set(report.violations[0]["robots"]) == {"c0", "c1"}


def test_simulate_with_delays_stays_safe():
    plan = cpsm.solve(swap_scenario(4))
    result = cpsm.simulate(plan, delays=[f"c0:10@{plan.makespan / 4}"])
    assert result.status == "completed"
    assert result.makespan >= result.planned_makespan
    assert cpsm.verify(result.executed).ok
    randomised = cpsm.simulate(plan, random=3, seed=7)
    assert cpsm.executed_plan(randomised).verification.ok


def test_render_every_kind():
    plan = cpsm.solve(str(PAPER))
    for kind in ("map", "project", "schedule"):
        svg = cpsm.render(plan, kind)
        assert svg.startswith("<") and svg.rstrip().endswith("</svg>")
    assert "<html" in cpsm.render(plan, "html").lower()
    assert cpsm.render(plan, "map", png=True)[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(ValueError):
        cpsm.render(plan, "nonsense")


def test_bad_scenario_names_field_and_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("bounds: [0, 0, 100, 100]\nrobots:\n  - name: a\n    start: [10, 10]\n    goal: [90, 90]\n    radius: -1\n")
    with pytest.raises(cpsm.ScenarioError) as info:
        cpsm.solve(bad)
    assert info.value.field == "robots[0].radius"
    assert info.value.line == 6
    assert info.value.file == str(bad)
    with pytest.raises(cpsm.ScenarioError) as info:
        cpsm.scenario(bounds=[0, 0, 10, 10], robots=[{"start": [1, 1], "goal": "far"}])
    assert info.value.field == "robots[0].goal"
    with pytest.raises(cpsm.ScenarioError):
        cpsm.load_scenario(tmp_path / "missing.yaml")


def test_bad_plan_file_names_field(tmp_path):
    path = tmp_path / "plan.json"
    data = json.loads(cpsm.solve(swap_scenario(2)).to_json())
    data["robots"][1]["radius"] = -2
    path.write_text(json.dumps(data))
    with pytest.raises(cpsm.PlanFormatError, match=r"robots\[1\]\.radius"):
        cpsm.load_plan(path)


def test_no_plan_raises_with_status_and_robots():
    # A wall with no gap: the goal cannot be reached.
    s = cpsm.scenario(bounds=[0, 0, 100, 100],
                      obstacles=[{"rectangle": {"min": [45, 0], "max": [55, 100]}}],
                      robots=[{"name": "stuck", "start": [10, 50], "goal": [90, 50], "radius": 1}])
    with pytest.raises(cpsm.SolveError) as info:
        cpsm.solve(s)
    assert info.value.status == "no path"
    assert info.value.robots == ["stuck"]
    assert cpsm.solve(s, check=False).status == "no path"
    with pytest.raises(ValueError):
        cpsm.solve(s, method="fastest")
    with pytest.raises(ValueError, match="space-time"):
        cpsm.solve(s, method="space-time", conflicts="nodes")
    with pytest.raises(ValueError, match="planner.m"):
        cpsm.solve(s, m_min=5, m_max=2)


def test_the_gil_is_released_while_planning():
    s = swap_scenario(2, planner={"method": "pso", "particles": 100, "iterations": 500})
    ticks = 0
    done = threading.Event()

    def run():
        cpsm.solve(s, threads=1)
        done.set()

    worker = threading.Thread(target=run)
    started = time.monotonic()
    worker.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    worker.join()
    elapsed = time.monotonic() - started
    # With the GIL held for the whole solve the loop could not run at all meanwhile.
    assert elapsed > 0.05
    assert ticks > 10


def test_example_script(tmp_path):
    out = tmp_path / "plan.json"
    import sys
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    done = subprocess.run([sys.executable, str(SOURCE / "examples" / "solve.py"), str(PAPER), str(out)],
                          env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert "makespan" in done.stdout
    assert cpsm.load_plan(out).to_json() == cpsm.solve(str(PAPER)).to_json()
    bad = tmp_path / "bad.yaml"
    bad.write_text("bounds: [0, 0, 10, 10]\nrobots: []\n")
    done = subprocess.run([sys.executable, str(SOURCE / "examples" / "solve.py"), str(bad), str(out)],
                          env=env, capture_output=True, text=True)
    assert done.returncode == 2 and "robots" in done.stderr


def test_maps_from_a_scen_and_a_ros_map(tmp_path):
    """A MovingAI .scen solved from Python, and a ROS map named by a scenario's map: entry."""
    s = cpsm.load_scen(SOURCE / "examples" / "maps" / "rooms-32.scen", agents=6, radius=0.35)
    assert len(s.robots) == 6 and s.robots[0].name == "a0"
    plan = cpsm.solve(s, time_limit=30)
    assert plan.verification.ok
    text = cpsm.scenario_yaml(s, "six agents")
    assert text.startswith("# six agents\nbounds:") and "rectangle" in text
    office = cpsm.load_scenario(SOURCE / "examples" / "office.yaml")
    assert office.obstacle_count > 10
    with pytest.raises(cpsm.ScenarioError) as e:
        cpsm.load_scen(SOURCE / "examples" / "maps" / "rooms-32.scen", agents=1000)
    assert e.value.field == "agents"


def test_node_model_plans_that_collide_only_when_asked():
    s = swap_scenario(4, radius=2.0)
    with pytest.raises(cpsm.SolveError) as e:
        cpsm.solve(s, conflicts="nodes", repair=False)
    assert e.value.status == "collides"
    plan = cpsm.solve(s, conflicts="nodes", repair=False, allow_collisions=True)
    assert not plan.verification.ok


def test_event_network_tables():
    """A team whose node diagram does not hold gets the schedule's event network."""
    plan = cpsm.solve(SOURCE / "examples" / "first.yaml")
    p = plan.project
    assert p["kind"] == "events" and p["orders"]
    assert abs(p["project_time"] - plan.makespan) < 1e-9
    assert all(a["TF"] >= -1e-9 for a in p["activities"])


def test_python_checks_what_the_cli_checks():
    plan = cpsm.solve(swap_scenario(2))
    for safe_time in (float("inf"), float("nan"), -1.0, 1e300):
        with pytest.raises(ValueError, match="safe_time"):
            cpsm.solve(swap_scenario(2), safe_time=safe_time)
    with pytest.raises(ValueError, match="threads"):
        cpsm.solve(swap_scenario(2), threads=10**9)
    with pytest.raises(ValueError, match="random"):
        cpsm.simulate(plan, random=10**9)
    with pytest.raises(ValueError, match="random"):
        cpsm.simulate(plan, random=10001)
    with pytest.raises(ValueError, match="random"):
        cpsm.simulate(plan, random=-1)
    for max_delay in (float("nan"), -1.0, 0.0, 1e9):
        with pytest.raises(ValueError, match="max_delay"):
            cpsm.simulate(plan, random=1, max_delay=max_delay)
    for width in (float("nan"), float("inf"), 10.0, 1e9):
        with pytest.raises(ValueError, match="width"):
            cpsm.render(plan, "map", width=width)
    with pytest.raises(ValueError, match="scale"):
        cpsm.render(plan, "map", scale=float("nan"))
    assert cpsm.simulate(plan, random=10000, seed=3).status == "completed"


def test_a_plan_no_robot_can_follow_is_not_simulated_or_drawn():
    data = json.loads(cpsm.solve(swap_scenario(2)).to_json())
    knots = data["robots"][0]["trajectory"]
    data["robots"][0]["trajectory"] = [knots[0], [5e-324, *knots[-1][1:]]]
    impossible = cpsm.plan_from_json(json.dumps(data))
    assert not cpsm.verify(impossible).ok
    with pytest.raises(cpsm.PlanFormatError, match="no robot can follow"):
        cpsm.simulate(impossible)
    with pytest.raises(cpsm.PlanFormatError, match="no robot can follow"):
        cpsm.render(impossible, "map")
