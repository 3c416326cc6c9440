bounds: [0, 0, 100, 100]
robots:
  - {start: [10, 10], goal: [20, 20]}
---
bounds: [0, 0, 1, 1]
