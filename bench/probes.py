#!/usr/bin/env python3
"""Scenario generators for the stress probes and the MAPF map families of docs/BENCHMARKS.md.

Each writes one cpsm scenario (YAML) to stdout; every random choice comes from the seed, so a
command line names one instance for ever:

  probes.py lanes N                 N robots, each in its own lane, no obstacles (no conflicts)
  probes.py polygon V [ROBOTS]      one comb-shaped polygon of V vertices, 5 robots crossing it
  probes.py squares K [ROBOTS]      K squares on a jittered grid, 5 robots
  probes.py triangles K [ROBOTS]    K long thin triangles (slivers) at random, overlapping
  probes.py crossing N              N robots crossing an open square map (starts and goals on
                                    a ring, each to the far side)
  probes.py zigzag V                one zig-zag polygon of V vertices (sharp teeth both ways)
  probes.py corners K               K squares touching at their corners (a checkerboard)
  probes.py shallow K               K long thin triangles crossing each other at shallow angles
  probes.py random256 ROBOTS [SEED] a 256 x 256 grid, 10% of the cells blocked at random
  probes.py room|maze|random|warehouse ROBOTS [SEED]
        the standard MAPF families (Stern et al., "Multi-Agent Pathfinding: Definitions,
        Variants, and Benchmarks", SoCS 2019) as polygon maps: blocked cells merged into
        rectangles, robots at the centres of distinct free cells, of three sizes (radius 0.40,
        0.45 or 0.49 cell: a mixed fleet; --distinct-radii draws each robot's in [0.40, 0.49]).
          room       64 x 64, 8 x 8 rooms of 7 x 7 cells, walls of one cell, doors between
          maze       128 x 128, corridors one cell wide (depth-first maze)
          random     64 x 64, 10% of the cells blocked at random (one connected free part)
          warehouse  800 shelves of 10 x 1 cells in 20 columns x 40 rows, aisles 2 wide
"""
import math
import random
import sys


def emit(bounds, obstacles, robots, extra=""):
    out = [f"bounds: [{bounds[0]}, {bounds[1]}, {bounds[2]}, {bounds[3]}]"]
    out.append("obstacles:" if obstacles else "obstacles: []")
    for o in obstacles:
        out.append(o)
    out.append("robots:")
    for name, start, goal, radius in robots:
        out.append(f"  - {{name: {name}, start: [{start[0]:.6g}, {start[1]:.6g}], "
                   f"goal: [{goal[0]:.6g}, {goal[1]:.6g}], radius: {radius:.6g}}}")
    if extra:
        out.append(extra)
    sys.stdout.write("\n".join(out) + "\n")


def rect(x0, y0, x1, y1):
    return f"  - rectangle: {{min: [{x0:.6g}, {y0:.6g}], max: [{x1:.6g}, {y1:.6g}]}}"


def poly(points):
    return "  - polygon: [" + ", ".join(f"[{x:.9g}, {y:.9g}]" for x, y in points) + "]"


def lanes(n):
    robots = [(f"r{i}", (5, 5 + 4 * i), (995, 5 + 4 * i), 1) for i in range(n)]
    emit((0, 0, 1000, 4 * n + 10), [], robots)


def edge_robots(count, size=1000.0, radius=1.0):
    """Robots from the left edge to the right and from the bottom to the top, spread out."""
    robots = []
    for k in range(count):
        t = 100 + (size - 200) * (k + 0.5) / count
        u = 100 + (size - 200) * (((k * 7 + 3) % count) + 0.5) / count
        if k % 2 == 0:
            robots.append((f"r{k}", (5, t), (size - 5, u), radius))
        else:
            robots.append((f"r{k}", (t, 5), (u, size - 5), radius))
    return robots


def polygon(v, count=5):
    """A comb: teeth hanging down from a spine across the middle of the map, V vertices."""
    teeth = max(1, (v - 4) // 4)
    x0, x1, top, spine, tip = 50.0, 950.0, 700.0, 680.0, 300.0
    w = (x1 - x0) / teeth
    pts = [(x0, top), (x1, top)]
    # Down the teeth from right to left: each tooth is 4 vertices (gap between teeth 40%).
    for k in reversed(range(teeth)):
        a, b = x0 + k * w, x0 + (k + 1) * w
        pts += [(b, spine), (b - 0.0, tip), (a + 0.4 * w, tip), (a + 0.4 * w, spine)]
    emit((0, 0, 1000, 1000), [poly(pts)], edge_robots(count))


def squares(k, count=5, seed=1):
    rng = random.Random(seed)
    side = math.ceil(math.sqrt(k))
    cell = 800.0 / side
    obstacles = []
    for n in range(k):
        i, j = n % side, n // side
        s = cell * rng.uniform(0.3, 0.5)
        cx = 100 + (i + 0.5) * cell + rng.uniform(-0.2, 0.2) * cell
        cy = 100 + (j + 0.5) * cell + rng.uniform(-0.2, 0.2) * cell
        obstacles.append(rect(cx - s / 2, cy - s / 2, cx + s / 2, cy + s / 2))
    emit((0, 0, 1000, 1000), obstacles, edge_robots(count))


def triangles(k, count=5, seed=1):
    rng = random.Random(seed)
    obstacles = []
    for _ in range(k):
        cx, cy = rng.uniform(100, 900), rng.uniform(100, 900)
        a = rng.uniform(0, math.pi)
        length, width = rng.uniform(40, 160), rng.uniform(0.5, 2.0)
        dx, dy = math.cos(a) * length / 2, math.sin(a) * length / 2
        nx, ny = -math.sin(a) * width / 2, math.cos(a) * width / 2
        obstacles.append(poly([(cx - dx, cy - dy), (cx + dx + nx, cy + dy + ny), (cx + dx - nx, cy + dy - ny)]))
    emit((0, 0, 1000, 1000), obstacles, edge_robots(count, radius=0.2))


def crossing(n):
    size = max(200.0, 6.0 * n / math.pi)
    c = size / 2
    robots = []
    for k in range(n):
        a = 2 * math.pi * k / n
        r = c - 5
        robots.append((f"r{k}", (c + r * math.cos(a), c + r * math.sin(a)),
                       (c - r * math.cos(a + 0.3), c - r * math.sin(a + 0.3)), 1))
    emit((0, 0, size, size), [], robots)


def zigzag(v, count=5):
    """A saw blade across the map: V vertices, teeth 200 deep and 1800 / V wide."""
    teeth = max(2, v - 2)
    pts = [(50 + 900.0 * k / (teeth - 1), 500 + (100 if k % 2 else -100)) for k in range(teeth)]
    pts += [(950, 300), (50, 300)][: max(0, v - teeth)]
    emit((0, 0, 1000, 1000), [poly(pts)], edge_robots(count))


def corners(k, count=5):
    """K unit squares of a checkerboard: each touches four others at its corners only."""
    side = math.ceil(math.sqrt(2 * k))
    cell = 800.0 / side
    obstacles = []
    for n in range(side * side):
        i, j = n % side, n // side
        if (i + j) % 2 or len(obstacles) >= k:
            continue
        obstacles.append(rect(100 + i * cell, 100 + j * cell, 100 + (i + 1) * cell, 100 + (j + 1) * cell))
    emit((0, 0, 1000, 1000), obstacles, edge_robots(count, radius=0.2))


def shallow(k, count=5, seed=1):
    """K slivers 300 long and 0.5 wide, all within 2 degrees of the same direction."""
    rng = random.Random(seed)
    obstacles = []
    for _ in range(k):
        cx, cy = rng.uniform(200, 800), rng.uniform(100, 900)
        a = rng.uniform(-math.radians(2), math.radians(2))
        dx, dy = math.cos(a) * 150, math.sin(a) * 150
        nx, ny = -math.sin(a) * 0.25, math.cos(a) * 0.25
        obstacles.append(poly([(cx - dx, cy - dy), (cx + dx + nx, cy + dy + ny), (cx + dx - nx, cy + dy - ny)]))
    emit((0, 0, 1000, 1000), obstacles, edge_robots(count, radius=0.2))


# --- grid maps -------------------------------------------------------------------------------

def room_grid():
    n, room = 64, 8
    g = [[0] * n for _ in range(n)]
    rng = random.Random(11)
    for y in range(n):
        for x in range(n):
            if (x % room == room - 1) or (y % room == room - 1):
                g[y][x] = 1
    # A door in each wall between two neighbouring rooms.
    for ry in range(n // room):
        for rx in range(n // room):
            if rx + 1 < n // room:
                g[ry * room + rng.randrange(room - 1)][rx * room + room - 1] = 0
            if ry + 1 < n // room:
                g[ry * room + room - 1][rx * room + rng.randrange(room - 1)] = 0
    return g


def maze_grid():
    n = 128
    g = [[1] * n for _ in range(n)]
    rng = random.Random(12)
    cells = (n - 1) // 2  # cells at odd coordinates
    stack = [(0, 0)]
    seen = {(0, 0)}
    g[1][1] = 0
    while stack:
        x, y = stack[-1]
        options = [(x + dx, y + dy) for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))
                   if 0 <= x + dx < cells and 0 <= y + dy < cells and (x + dx, y + dy) not in seen]
        if not options:
            stack.pop()
            continue
        nx, ny = rng.choice(options)
        g[2 * ny + 1][2 * nx + 1] = 0
        g[y + ny + 1][x + nx + 1] = 0
        seen.add((nx, ny))
        stack.append((nx, ny))
    return g


def random_grid():
    n = 64
    rng = random.Random(13)
    while True:
        g = [[1 if rng.random() < 0.10 else 0 for _ in range(n)] for _ in range(n)]
        free = [(x, y) for y in range(n) for x in range(n) if not g[y][x]]
        # Keep the largest connected free part only (the benchmark's instances are solvable).
        part = component(g, free[0])
        if len(part) > 0.85 * len(free):
            for x, y in free:
                if (x, y) not in part:
                    g[y][x] = 1
            return g


def random256_grid():
    n = 256
    rng = random.Random(17)
    g = [[1 if rng.random() < 0.10 else 0 for _ in range(n)] for _ in range(n)]
    free = [(x, y) for y in range(n) for x in range(n) if not g[y][x]]
    part = component(g, free[0])
    for x, y in free:
        if (x, y) not in part:
            g[y][x] = 1
    return g


def warehouse_grid():
    cols, rows, shelf, aisle = 20, 40, 10, 2
    w, h = cols * (shelf + aisle) + aisle, rows * (1 + aisle) + aisle
    g = [[0] * w for _ in range(h)]
    for r in range(rows):
        for c in range(cols):
            y = aisle + r * (1 + aisle)
            x0 = aisle + c * (shelf + aisle)
            for x in range(x0, x0 + shelf):
                g[y][x] = 1
    return g


def component(g, seed):
    h, w = len(g), len(g[0])
    part, todo = {seed}, [seed]
    while todo:
        x, y = todo.pop()
        for nx, ny in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
            if 0 <= nx < w and 0 <= ny < h and not g[ny][nx] and (nx, ny) not in part:
                part.add((nx, ny))
                todo.append((nx, ny))
    return part


def rectangles(g):
    """Blocked cells as rectangles: runs along each row, merged with the same run below."""
    h, w = len(g), len(g[0])
    open_runs, done = {}, []
    for y in range(h + 1):
        runs, x = [], 0
        while y < h and x < w:
            if g[y][x]:
                x0 = x
                while x < w and g[y][x]:
                    x += 1
                runs.append((x0, x))
            else:
                x += 1
        current = {}
        for run in runs:
            current[run] = open_runs.pop(run, y)  # the row this rectangle began on
        for (x0, x1), y0 in open_runs.items():
            done.append((x0, y0, x1, y))
        open_runs = current
    return sorted(done)


def grid_scenario(kind, robots, seed, distinct=False):
    g = {"room": room_grid, "maze": maze_grid, "random": random_grid, "warehouse": warehouse_grid,
         "random256": random256_grid}[kind]()
    h, w = len(g), len(g[0])
    # Grid row y is drawn with y up; the map's cells are unit squares.
    obstacles = [rect(x0, y0, x1, y1) for x0, y0, x1, y1 in rectangles(g)]
    free = sorted(component(g, next((x, y) for y in range(h) for x in range(w) if not g[y][x])))
    rng = random.Random(seed)
    starts = rng.sample(free, robots)
    goals = rng.sample(free, robots)
    out = []
    for k in range(robots):
        r = rng.uniform(0.40, 0.49) if distinct else rng.choice((0.40, 0.45, 0.49))
        (sx, sy), (gx, gy) = starts[k], goals[k]
        out.append((f"r{k}", (sx + 0.5, sy + 0.5), (gx + 0.5, gy + 0.5), r))
    emit((0, 0, w, h), obstacles, out)


def main(argv):
    if len(argv) < 2:
        sys.exit(__doc__)
    distinct = "--distinct-radii" in argv
    argv = [a for a in argv if a != "--distinct-radii"]
    kind, args = argv[1], [int(a) for a in argv[2:]]
    probes = {"lanes": lanes, "polygon": polygon, "squares": squares, "triangles": triangles,
              "crossing": crossing, "zigzag": zigzag, "corners": corners, "shallow": shallow}
    if kind in probes:
        probes[kind](*args)
    elif kind in ("room", "maze", "random", "warehouse", "random256"):
        grid_scenario(kind, args[0], args[1] if len(args) > 1 else 1, distinct)
    else:
        sys.exit(f"unknown probe {kind}\n{__doc__}")


if __name__ == "__main__":
    main(sys.argv)
