bounds: [0, 0, 100, 100]
robots:
  - {start: [10, 10], goal: [20, 20], radius: 1e100}
