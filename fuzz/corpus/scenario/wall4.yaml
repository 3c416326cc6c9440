bounds: [0, 0, 100, 100]
obstacles:
  - polygon: [[40, -10], [60, -10], [40, 110]]
  - polygon: [[60, -10], [60, 110], [40, 110]]
robots:
  - start: [10, 50]
    goal: [90, 50]
