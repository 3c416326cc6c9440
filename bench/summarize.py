#!/usr/bin/env python3
"""Fills the tables of docs/BENCHMARKS.md from the raw results of one bench/run_all run.

Each table sits between <!-- BEGIN name --> and <!-- END name --> markers; the prose around them
is kept. Usage: bench/summarize.py RESULTS_DIR BENCHMARKS_MD
"""
import csv
import math
import re
import statistics
import sys
from collections import defaultdict
from pathlib import Path


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def median(values):
    return statistics.median(values) if values else None


def quantile(values, q):
    if not values:
        return None
    v = sorted(values)
    k = (len(v) - 1) * q
    lo, hi = math.floor(k), math.ceil(k)
    return v[lo] + (v[hi] - v[lo]) * (k - lo)


def secs(x):
    if x is None:
        return "—"
    if x < 1e-3:
        return f"{x * 1e6:.0f} µs"
    if x < 1:
        return f"{x * 1e3:.1f} ms"
    return f"{x:.2f} s"


def table(header, body):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in body]
    return "\n".join(out)


PLANNER_NAMES = {
    "cpsm-auto": "cpsm auto (default)",
    "cpsm-visibility": "cpsm visibility (exact)",
    "cpsm-pso": "cpsm PSO (paper's parameters)",
    "ompl-rrtstar": "OMPL RRT*",
    "ompl-informed-rrtstar": "OMPL Informed RRT*",
    "ompl-bitstar": "OMPL BIT*",
    "ompl-prmstar": "OMPL PRM*",
}


def planners(results):
    data = rows(results / "planners.csv")
    kinds = list(dict.fromkeys(r["kind"] for r in data))
    out = []
    for kind in kinds:
        sel = [r for r in data if r["kind"] == kind]
        scenes = len({r["scene"] for r in sel})
        edges = [int(r["edges"]) for r in sel]
        out.append(f"**{kind}** ({scenes} scenes, {min(edges)}–{max(edges)} obstacle edges)\n")
        body = []
        for planner in dict.fromkeys(r["planner"] for r in sel):
            p = [r for r in sel if r["planner"] == planner]
            ratios = [float(r["final_ratio"]) for r in p if float(r["final_ratio"]) > 0]
            t5 = [float(r["seconds_to_5pct"]) for r in p if float(r["seconds_to_5pct"]) >= 0]
            t1 = [float(r["seconds_to_1pct"]) for r in p if float(r["seconds_to_1pct"]) >= 0]
            body.append([PLANNER_NAMES.get(planner, planner), f"{len(ratios)}/{len(p)}", f"{len(t5)}/{len(p)}",
                         f"{len(t1)}/{len(p)}", f"{median(ratios):.4f}" if ratios else "—",
                         f"{max(ratios):.4f}" if ratios else "—", secs(median(t5)), secs(median(t1))])
        out.append(table(["planner", "path found", "within 5%", "within 1%", "median length / optimum",
                          "worst", "median time to 5%", "median time to 1%"], body))
        out.append("")
    return "\n".join(out)


def pagmo(results):
    data = rows(results / "pagmo.csv")
    best = defaultdict(lambda: math.inf)
    for r in data:
        best[r["scene"]] = min(best[r["scene"]], float(r["fitness"]))
    body = []
    for opt in dict.fromkeys(r["optimizer"] for r in data):
        p = [r for r in data if r["optimizer"] == opt]
        ratio = [float(r["fitness"]) / best[r["scene"]] for r in p]
        feasible = sum(int(r["feasible"]) for r in p)
        rate = [int(r["evaluations"]) / float(r["seconds"]) for r in p if float(r["seconds"]) > 0]
        within = sum(1 for x in ratio if x <= 1.01)
        body.append([opt, f"{feasible}/{len(p)}", f"{within}/{len(p)}", f"{median(ratio):.4f}",
                     f"{quantile(ratio, 0.25):.4f}–{quantile(ratio, 0.75):.4f}", f"{max(ratio):.4f}",
                     f"{median(rate) / 1e3:.0f} k"])
    scenes = sorted({r["scene"] for r in data}, key=int)
    seeds = len({r["seed"] for r in data})
    head = (f"Scenes {', '.join(scenes)} of the issue-2 set, m = {data[0]['m']}, {seeds} seeds each; fitness ÷ "
            "the best fitness any optimiser reached on that scene.\n\n")
    return head + table(["optimiser", "feasible", "within 1% of best", "median", "interquartile range", "worst",
                         "evaluations / s"], body)


def schedule(results):
    data = rows(results / "schedule.csv")
    by = defaultdict(dict)
    for r in data:
        by[r["instance"]][r["method"]] = r
    classes = defaultdict(list)
    for name, methods in by.items():
        classes[name.split("-")[0]].append((name, methods))
    body, losses, zone_losses = [], [], []
    for cls, items in classes.items():
        c_ratio, p_ratio, deadlocks, c_wait, p_wait, o_wait, proved = [], [], 0, [], [], [], 0
        t_c, t_o, z_ratio = [], [], []
        for name, m in items:
            opt = float(m["optimal"]["makespan"])
            c = float(m["cpsm"]["makespan"]) / opt
            c_ratio.append(c)
            if "cpsm-zone-by-zone" in m:
                z = float(m["cpsm-zone-by-zone"]["makespan"]) / opt
                z_ratio.append(z)
                if z > 1 + 1e-6:
                    zone_losses.append(f"{name}: zone by zone {float(m['cpsm-zone-by-zone']['makespan']):.1f} "
                                       f"(+{(z - 1) * 100:.1f}%), with the order search "
                                       f"{float(m['cpsm']['makespan']):.1f} (+{(c - 1) * 100:.1f}%), optimal {opt:.1f}")
            c_wait.append(float(m["cpsm"]["waiting"]))
            o_wait.append(float(m["optimal"]["waiting"]))
            proved += int(m["optimal"]["proved_optimal"])
            t_c.append(float(m["cpsm"]["seconds"]))
            t_o.append(float(m["optimal"]["seconds"]))
            if float(m["prioritized"]["makespan"]) < 0:
                deadlocks += 1
            else:
                p_ratio.append(float(m["prioritized"]["makespan"]) / opt)
                p_wait.append(float(m["prioritized"]["waiting"]))
            if c > 1 + 1e-6:
                losses.append(f"{name} ({m['cpsm']['robots']} robots, {m['cpsm']['zones']} zones): CPSM "
                              f"{float(m['cpsm']['makespan']):.1f} vs optimal {opt:.1f} (+{(c - 1) * 100:.1f}%)")
        body.append([cls, len(items), f"{sum(1 for x in c_ratio if x <= 1 + 1e-6)}/{len(items)}",
                     f"{statistics.mean(z_ratio):.4f} / {max(z_ratio):.4f}" if z_ratio else "—",
                     f"{statistics.mean(c_ratio):.4f}", f"{max(c_ratio):.4f}",
                     f"{statistics.mean(p_ratio):.4f}" if p_ratio else "—", f"{max(p_ratio):.4f}" if p_ratio else "—",
                     deadlocks, f"{sum(c_wait):.0f} / {sum(p_wait):.0f} / {sum(o_wait):.0f}", f"{proved}/{len(items)}",
                     secs(median(t_c)), secs(median(t_o))])
    text = table(["instances", "count", "CPSM optimal", "zone by zone ÷ optimal (mean / worst)",
                  "CPSM ÷ optimal (mean)", "worst", "prioritized ÷ optimal (mean)",
                  "worst", "prioritized deadlocks", "total waiting CPSM / prioritized / optimal", "optimum proved",
                  "CPSM time (median)", "branch and bound time (median)"], body)
    if losses:
        text += "\n\nWhere CPSM's orders lose to the optimum:\n\n" + "\n".join(f"- {x}" for x in losses)
    else:
        text += "\n\nCPSM (with its order search) reaches the optimum on every instance."
    if zone_losses:
        text += ("\n\nWhere CPSM's zone-by-zone orders (the float rule alone, `order_search_evaluations = 0`) lose, "
                 "and what the order search makes of them:\n\n" + "\n".join(f"- {x}" for x in zone_losses))
    return text


def fit(xs, ys):
    pts = [(math.log(x), math.log(y)) for x, y in zip(xs, ys) if x > 0 and y > 0]
    if len(pts) < 2:
        return None
    mx = sum(p[0] for p in pts) / len(pts)
    my = sum(p[1] for p in pts) / len(pts)
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    return sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx if sxx else None


def scale(results):
    data = rows(results / "scale.csv")
    out = []
    for kind, label in (("robots", "robots (100 hexagons, 1000×1000)"),
                        ("obstacles", "obstacles (decagons over 1000×1000, 10 robots)"),
                        ("fleet", "fleet (the robots scene scaled to n × n: the same robots per metre of edge)")):
        sel = [r for r in data if r["kind"] == kind]
        if not sel:
            continue

        def ratio(r):
            lb = float(r.get("lower_bound") or 0)
            return f"{float(r['makespan']) / lb:.3f}" if lb > 0 else "—"

        body = [[r["n"], r["robots"], r["obstacles"], r["edges"], r["zones"], secs(float(r["planning_seconds"])),
                 secs(float(r["scheduling_seconds"])), r["status"], f"{float(r['peak_rss_mb']):.0f} MB", ratio(r),
                 r.get("order_method", "—")] for r in sel]
        out.append(f"**{label}**\n")
        out.append(table(["n", "robots", "obstacles", "edges", "conflict zones", "planning", "scheduling", "status",
                          "peak memory", "makespan ÷ lower bound", "orders by"], body))
        steps = [("conflicts_s", "conflicts"), ("network_s", "network"), ("orders_s", "orders"),
                 ("rounds_s", "rounds"), ("search_s", "order search"), ("trajectories_s", "trajectories")]
        if kind != "obstacles" and all(k in sel[0] for k, _ in steps):
            out.append("\nScheduling by step:\n")
            out.append(table(["n"] + [name for _, name in steps],
                             [[r["n"]] + [secs(float(r[k])) for k, _ in steps] for r in sel]))
        n = [float(r["n"]) for r in sel]
        if len(n) < 3:
            continue
        fp = fit(n, [float(r["planning_seconds"]) for r in sel])
        fs = fit(n, [float(r["scheduling_seconds"]) for r in sel])
        fz = fit(n, [float(r["zones"]) for r in sel])
        if fp is not None and fs is not None:
            zones = f", conflict zones ∝ n^{fz:.2f}" if fz is not None else ""
            out.append(f"\nFitted growth (least squares on log–log): planning ∝ n^{fp:.2f}, scheduling ∝ n^{fs:.2f}"
                       f"{zones}.\n")
    return "\n".join(out)


def machine(results):
    return "```\n" + (results / "machine.txt").read_text().strip() + "\n```"


def micro(results):
    text = (results / "cpsm_bench.txt").read_text().strip()
    return "```\n" + text + "\n```"


def main():
    results, doc = Path(sys.argv[1]), Path(sys.argv[2])
    text = doc.read_text()
    for name, fn in (("machine", machine), ("planners", planners), ("pagmo", pagmo), ("schedule", schedule),
                     ("scale", scale), ("micro", micro)):
        pattern = re.compile(rf"(<!-- BEGIN {name} -->).*?(<!-- END {name} -->)", re.S)
        if not pattern.search(text):
            sys.exit(f"summarize: no BEGIN/END {name} markers in {doc}")
        content = fn(results)
        text = pattern.sub(lambda m: m.group(1) + "\n" + content + "\n" + m.group(2), text)
    doc.write_text(text)


if __name__ == "__main__":
    main()
