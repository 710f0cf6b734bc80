# Heavy lift: six 25 kg multirotors (0.9 m body radius) on a 16 m ring carry a 60 kg load on
# 15-18 m cables 100 m away, past a mast beside the route and a crane boom swinging across
# it. No planner or control section: every planner default derives from the team.
name: heavy-lift-6uav
description: "6 heavy-lift UAVs (25 kg), 60 kg payload on 15-18 m cables"
duration: 110.0
uav:
  mass: 25.0
  inertia: [1.5, 1.5, 2.6]
  body_radius: 0.9
  thrust_to_weight: 2.5
  torque_max: [40.0, 40.0, 15.0]
uavs:
  - [8.0, 0.0, 20.0]
  - [4.0, 6.93, 20.0]
  - [-4.0, 6.93, 20.0]
  - [-8.0, 0.0, 20.0]
  - [-4.0, -6.93, 20.0]
  - [4.0, -6.93, 20.0]
payload:
  mass: 60.0
cables:
  lengths: [15.0, 16.5, 18.0, 15.5, 17.0, 16.0]
obstacles:
  - {center: [-20.0, 40.0], radius: 3.0}
  - {center: [40.0, 65.0], radius: 2.0, velocity: [-1.0, 0.0]}
target: [5.0, 100.0, 22.0]
target_tolerance: 1.0
settle_speed: 0.1
