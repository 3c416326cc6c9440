bounds: [0, 0, 1e9, 200]
obstacles:
  - rectangle: {min: [100, 50], max: [140, 150]}
robots:
  - {start: [50, 100], goal: [200, 100], radius: 1}
