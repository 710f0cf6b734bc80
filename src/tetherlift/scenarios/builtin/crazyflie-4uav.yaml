# Crazyflie scale: four 40 g quadrotors (0.07 m body radius) on a 0.5 m square carry a 15 g
# payload on 0.4-0.5 m cables 3 m across a lab, past two slim poles and one drifting across
# the route. No planner or control section: every planner default derives from the team.
name: crazyflie-4uav
description: "4 Crazyflie-class UAVs (40 g), 15 g payload, lab poles"
duration: 40.0
uav:
  mass: 0.04
  inertia: [1.4e-5, 1.4e-5, 2.2e-5]
  body_radius: 0.07
  thrust_to_weight: 2.0
  torque_max: [0.007, 0.007, 0.002]
uavs:
  - [0.25, 0.25, 1.0]
  - [-0.25, 0.25, 1.0]
  - [-0.25, -0.25, 1.0]
  - [0.25, -0.25, 1.0]
payload:
  mass: 0.015
cables:
  lengths: [0.45, 0.4, 0.5, 0.42]
obstacles:
  - {center: [0.9, 1.2], radius: 0.1}
  - {center: [-0.6, 2.0], radius: 0.12}
  - {center: [1.2, 2.4], radius: 0.1, velocity: [-0.03, 0.0]}
target: [0.3, 3.0, 1.2]
target_tolerance: 0.05
settle_speed: 0.02
