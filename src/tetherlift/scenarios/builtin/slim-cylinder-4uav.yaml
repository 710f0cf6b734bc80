# The paper's Fig. 4: a slim cylinder (radius 0.8 m) dead ahead of a 4-UAV square 8 m wide.
# With c too small each UAV dodges it on its own and the team splits around it (the cylinder
# passes between the UAVs, over the cables); with c large enough the team goes round it as a
# whole. `tetherlift fig4` flies this mission over c and the cylinder's lateral offset.
# The UAVs start at the heights that make every cable just taut over the payload.
name: slim-cylinder-4uav
description: "Fig. 4: a slim cylinder dead ahead of a 4-UAV square, 6 kg payload"
duration: 120.0
uav:
  mass: 4.0
uavs:
  - [4.0, 4.0, 5.224]
  - [-4.0, 4.0, 5.075]
  - [-4.0, -4.0, 5.936]
  - [4.0, -4.0, 5.515]
payload:
  mass: 6.0
  position: [0.0, 0.0, 0.0]
cables:
  lengths: [7.7, 7.6, 8.2, 7.9]
obstacles:
  - {center: [0.0, 30.0], radius: 0.8}
target: [0.0, 60.0, 6.5]
target_tolerance: 0.5
planner:
  c: 0.5
