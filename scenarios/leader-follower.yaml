# Closed-loop leader-follower of thesis 3.1 (`uwbkit follow scenarios/leader-follower.yaml -o DIR`):
# a compact UAV with three anchors on an equilateral triangle (b = 0.2 m) follows a person who
# walks a loop with sharp turns (90 and about 135 degrees) at 1.2 m/s.
#
# `uwbkit follow` replaces the UAV's trajectory (here static: it only gives the start pose, 2.5 m
# behind the person, facing it, at 1.5 m) by the closed-loop flight: its anchors range to the
# person's tag by DS-TWR, the on-board follower turns the ranges into a velocity set-point, and the
# UAV flies it. `uwbkit simulate` runs the same file with the UAV hovering at its start.
#
# The tag is worn at the ankle (0.1 m): the thesis assumes the tag on the ground (the z = h
# projection of 3.1.1; `uwbkit follow --tag-height` sets what the follower assumes).
# Ranging errors of thesis Table 3.1 per anchor (bias 584, 695, 617 mm; sigma 41, 48, 38 mm of the
# range; per reception sigma_m = sigma_range / sqrt(6/16) for DS-TWR, docs/scenarios.md), which is
# also the calibration `uwbkit follow` assumes without --calibration.
name: leader-follower
description: closed-loop UAV leader-follower of thesis 3.1 - three UAV anchors (b = 0.2 m), a walker with sharp turns
duration_s: 120
seed: 1

site:
  bounds: {min: [0, 0, 0], max: [30, 22, 6]}

bodies:
  - id: leader
    kind: person
    trajectory:
      type: waypoints
      points: [[5, 5, 0], [22, 5, 0], [22, 16, 0], [13, 9, 0], [7, 17, 0]]
      speed_mps: 1.2
      loop: true
  - id: uav
    kind: uav
    trajectory: {type: static, position: [2.5, 5, 1.5], yaw_rad: 0}
    imu: {rate_hz: 100}

channel: {preset: ideal}
clock_defaults: {jitter_s: 0.01e-9}
anchors:
  - {id: U0, on: uav, offset: [0.2, 0.0, 0.0], bias_m: 0.584, sigma_m: 0.06695}
  - {id: U1, on: uav, offset: [-0.1, -0.1732, 0.0], bias_m: 0.695, sigma_m: 0.07838}
  - {id: U2, on: uav, offset: [-0.1, 0.1732, 0.0], bias_m: 0.617, sigma_m: 0.06205}

tags:
  - {id: L, on: leader, offset: [0, 0, 0.1]}

protocol:
  type: twr
  scheme: ds
  pairs: [[L, U0], [L, U1], [L, U2]]
  slot_s: 2e-3

outputs:
  truth_rate_hz: 20
