bounds: [0, 0, 100, 100]
obstacles:
  - rectangle: {min: [40, -10], max: [50, 50]}
  - rectangle: {min: [40, 50], max: [50, 110]}
robots:
  - start: [10, 50]
    goal: [90, 50]
