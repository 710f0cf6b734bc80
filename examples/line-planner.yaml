# A planner of your own (line_planner.py beside this file), named by module:Class: code, so
# it runs only when you allow it: tetherlift run examples/line-planner.yaml --allow-code
name: line-planner
description: "A user's planner: the paper's 4-UAV team flies straight at the target"
duration: 40.0
uav:
  mass: 4.0
uavs:
  - [5.0, 3.0, 5.0]
  - [4.0, -4.0, 5.0]
  - [-6.0, -6.0, 5.0]
  - [-1.0, 7.0, 5.0]
payload:
  mass: 6.0
  position: [0.0, 0.0, 0.0]
cables:
  lengths: [7.68, 7.55, 9.84, 8.66]
target: [0.0, 25.0, 7.0]
planner:
  kind: "line_planner:LinePlanner"
  speed_m_s: 1.0
