bounds: [0, 0, 100, 100]
obstacles:
  - rectangle: {min: [40, -10], max: [50, 60]}
  - rectangle: {min: [50, 40], max: [60, 110]}
robots:
  - start: [10, 50]
    goal: [90, 50]
