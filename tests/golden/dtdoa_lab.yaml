# Golden scenario of the dtdoa case (tests/golden/golden.py): scenarios/lab-2.5.yaml shortened
# to 2 s, seed 1. Keep it in step with that file only through scripts/regen-golden.
# Thesis 2.5.3 (DTDoA, experimental validation in the lab): a master and n = 5 anchors whose
# distances to the master are the thesis's rho_{i,m} = {6.063, 11.230, 9.716, 7.484, 4.048} m,
# Delta_{i,m} = 3 ms (slot_s), Delta_i = 1.1 ms (pair_gap_s), sigma_eta = 0.45 ns on every
# timestamp; a tag on the carriage that runs 3 m back and forth at about 1 m/s (the prismatic
# guide of thesis 2.5.3, Fig. 2.28) and a static tag.
#
# The thesis gives the distances, not the coordinates. Assumed layout (a 12 x 9 x 3 m room, the
# master near a corner under the ceiling, anchors on walls and tripods at different heights so
# the geometry is not planar); each anchor solves its distance to the master to 0.3 mm:
#   M  (0.300, 0.300, 2.600)
#   A1 (4.135, 4.500, 0.500)   |A1 - M| = 6.06277 m  (6.063)
#   A2 (7.753, 8.700, 2.600)   |A2 - M| = 11.22975 m (11.230)
#   A3 (9.500, 2.983, 1.000)   |A3 - M| = 9.71589 m  (9.716)
#   A4 (0.300, 7.652, 1.200)   |A4 - M| = 7.48411 m  (7.484)
#   A5 (3.926, 0.300, 0.800)   |A5 - M| = 4.04819 m  (4.048)
name: lab-2.5
description: DTDoA lab of thesis 2.5.3 - master + 5 anchors, carriage at 1 m/s over 3 m, one static tag
duration_s: 2
seed: 1

site:
  bounds: {min: [0, 0, 0], max: [12, 9, 3]}

channel:
  preset: hanyang            # DWM1001 fit, the same modules as the thesis

clock_defaults:
  skew_ppm: random           # uniform in +-10 ppm (the DWM1001's rated 10 ppm, thesis 2.5.3)
  skew_spread_ppm: 10
  offset_s: random
  jitter_s: 0.45e-9          # sigma_eta of thesis 2.5.3

bodies:
  - id: carriage
    kind: cart
    trajectory: {type: line, from: [4.5, 3.0, 0.8], to: [7.5, 3.0, 0.8], speed_mps: 1.0, back_and_forth: true}

anchors:
  - {id: M,  role: master, position: [0.300, 0.300, 2.600]}
  - {id: A1, position: [4.135, 4.500, 0.500]}
  - {id: A2, position: [7.753, 8.700, 2.600]}
  - {id: A3, position: [9.500, 2.983, 1.000]}
  - {id: A4, position: [0.300, 7.652, 1.200]}
  - {id: A5, position: [3.926, 0.300, 0.800]}

tags:
  - {id: T1, on: carriage, offset: [0, 0, 0.4]}   # on the vertical bar of the carriage
  - {id: T2, position: [6.0, 6.0, 1.2]}

protocol:
  type: dtdoa
  master: M
  order: [A1, A2, A3, A4, A5]
  slot_s: 3e-3               # Delta_{k,m} = k * 3 ms
  pair_gap_s: 1.1e-3         # Delta_i

outputs:
  truth_rate_hz: 100
