# A first scenario (docs/GUIDE.md walks through it): a 20 x 10 m hall with two shelves, three
# robots crossing it. Lengths in metres, speeds in m/s, times in seconds.
bounds: [0, 0, 20, 10]
obstacles:
  - rectangle: {min: [6, 2], max: [8, 8]}
  - rectangle: {min: [12, 2], max: [14, 8]}
robots:
  - {name: r1, start: [1, 5], goal: [19, 5], radius: 0.4}
  - {name: r2, start: [19, 1], goal: [1, 9], radius: 0.4, max_speed: 0.8}
  - {name: r3, start: [10, 9.5], goal: [10, 0.5], radius: 0.3}
schedule:
  safe_time: 1    # the paper's ST: at least 1 s between two robots at one crossing
