# The paper's example (Section IV): a 300 x 200 field, three robots, n = 100, time_max = 500,
# ST = 5. The obstacles of the paper's Fig. 1 are not published; these are drawn so that the
# three shortest paths cross the way Fig. 6 shows: robot 1 meets robot 3 at B and then robot 2
# at C; robots 2 and 3 meet at A (A first on both their paths). The wide block forces robot 1
# over its top-right corner and robot 2 under it; the other shapes are clutter.
bounds: [0, 0, 300, 200]
obstacles:
  - polygon: [[30, 112], [150, 112], [150, 150], [30, 150]]     # forces r1 over, r2 under
  - circle: {center: [90, 40], radius: 10}
  - rectangle: {min: [205, 15], max: [235, 45]}
  - polygon: [[215, 150], [260, 160], [245, 185], [210, 175]]
  - polygon: [[120, 20], [150, 30], [135, 55]]
robots:
  - name: r1
    start: [0, 180]
    goal: [280, 20]
    radius: 2
  - name: r2
    start: [20, 120]
    goal: [300, 80]
    radius: 2
  - name: r3
    start: [20, 60]
    goal: [280, 130]
    radius: 2
planner:
  method: auto          # the exact planner; `--planner pso` runs the paper's PSO sweep
  particles: 100        # n
  iterations: 500       # time_max
  m: [2, 22]
  seed: 1
schedule:
  safe_time: 5          # ST
