# The paper's Section IV with its Table I paths given (robots are only scheduled). Table I's last
# point of robot 3 reads (280, 103), but Section IV gives G3 = (280, 130) and the stated total of
# 905.98 only adds up with (280, 130): that is used here. Speed 1, ST = 5, point robots.
# Run: build/cpsm solve examples/paper_table1.yaml --out plan.json --tables
bounds: [0, 0, 300, 200]
robots:
  - name: r1
    start: [0, 180]
    goal: [280, 20]
    path: [[0, 180], [44.53, 185.7], [82.68, 180.26], [111.23, 158], [140.29, 136.63], [171.19, 118.48],
           [196.27, 90.14], [228.46, 74.26], [261.86, 60.48], [280, 20]]
  - name: r2
    start: [20, 120]
    goal: [300, 80]
    path: [[20, 120], [90.02, 110.19], [160.04, 100.32], [230.03, 90.23], [300, 80]]
  - name: r3
    start: [20, 60]
    goal: [280, 130]
    path: [[20, 60], [69.04, 84.97], [120.3, 101.71], [176.72, 99.31], [232.3, 100], [280, 130]]
schedule:
  safe_time: 5
