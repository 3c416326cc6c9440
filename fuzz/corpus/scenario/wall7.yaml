bounds: [0, 0, 100, 100]
obstacles:
  - rectangle: {min: [-10, 40], max: [50, 60]}
  - rectangle: {min: [50, 40], max: [110, 60]}
robots:
  - start: [30, 10]
    goal: [70, 90]
