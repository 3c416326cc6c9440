bounds: [0, 0, 100, 100]
robots:
  - {name: "a\xff", start: [10, 10], goal: [20, 20]}
