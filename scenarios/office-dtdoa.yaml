# A second DTDoA site for `uwbkit demo --scenario` (the covariance checks of docs/validation.md):
# an open-plan office of 24 x 12 m whose anchors cover only the first 18 m - the east end
# (x 18-23.5 m, a kitchen and a printer corner) lies outside their hull, up to 5.8 m beyond it.
# A master and eight anchors on the walls and two columns, at 2.2-2.8 m with two low ones
# (0.9 m on the columns) so that 3-D fixes have a height; radios with a finer stamp (0.30 ns
# jitter, as newer UWB chips), a 2 % base packet loss (single-frame arrivals, cycles without
# the master's frames), and clocks whose skew wanders (0.002 ppm / sqrt s, a plain crystal:
# the 0.5 s clock fits assume a steady rate within their window). Channel: the
# DWM1001 line-of-sight fit, as the lab.
#
# Assumed (a synthetic site): the layout below; ten people walking anywhere in the room
# (walker trajectories, 1.3 m/s, tags at 1.2 m); truth at 10 Hz.
name: office-dtdoa
description: 24 x 12 m office, master + 8 anchors covering 18 m, 10 walkers (some beyond the hull)
duration_s: 60
seed: 5

site:
  bounds: {min: [0, 0, 0], max: [24, 12, 3]}

channel:
  preset: hanyang
  packet_loss: 0.02

clock_defaults:
  skew_ppm: random
  skew_spread_ppm: 10
  offset_s: random
  jitter_s: 0.30e-9
  skew_walk_ppm: 0.002

anchors:
  - {id: M,  role: master, position: [0.3, 6.0, 2.8]}
  - {id: A1, position: [0.3, 0.3, 2.2]}
  - {id: A2, position: [9.0, 0.3, 2.6]}
  - {id: A3, position: [17.7, 0.3, 2.2]}
  - {id: A4, position: [17.7, 6.0, 2.8]}
  - {id: A5, position: [17.7, 11.7, 2.2]}
  - {id: A6, position: [9.0, 11.7, 2.6]}
  - {id: A7, position: [5.0, 6.0, 0.9]}
  - {id: A8, position: [13.0, 6.0, 0.9]}

tags:
  - group: {count: 10, id_prefix: "W"}
    trajectory: {type: walker, area: {min: [0.8, 0.8, 1.2], max: [23.5, 11.2, 1.2]}, z: 1.2}

protocol:
  type: dtdoa
  master: M
  order: [A1, A2, A3, A4, A5, A6, A7, A8]
  slot_s: 3e-3
  pair_gap_s: 1.1e-3

outputs:
  truth_rate_hz: 10
