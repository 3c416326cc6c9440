# Six robots of an office (examples/maps/office.yaml, a ROS map_server map): three start in the
# upper rooms and go to the lower ones, three the other way, all through one corridor 1.2 m wide
# and doors 0.9 m wide. Lengths in metres, speeds in m/s.
map: maps/office.yaml           # obstacles, bounds and boundary from the map (unknown cells: obstacles)
robots:
  - {name: r1, start: [-4.5, 1.5], goal: [2.8, -1.3], radius: 0.25, max_speed: 0.8}
  - {name: r2, start: [-1.5, 1.5], goal: [-4.5, -1.3], radius: 0.25, max_speed: 0.8}
  - {name: r3, start: [4.5, 1.5], goal: [0.0, -3.0], radius: 0.3, max_speed: 0.6}
  - {name: r4, start: [-4.5, -3.0], goal: [1.5, 1.5], radius: 0.25, max_speed: 0.8}
  - {name: r5, start: [0.5, -1.3], goal: [-4.5, 3.4], radius: 0.2, max_speed: 1.0}
  - {name: r6, start: [3.0, -3.2], goal: [4.5, 3.4], radius: 0.2, max_speed: 1.0}
