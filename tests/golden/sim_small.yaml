# Golden scenario of the simulate case (tests/golden/golden.py): a change in the simulator's
# output under this seed shows up as a failing golden_simulate test (regenerate: scripts/regen-golden).
name: golden-small
description: DTDoA, a master, 3 anchors behind one wall, a walking tag and a static one
duration_s: 0.08
seed: 42
site:
  bounds: {min: [0, 0, 0], max: [10, 8, 3]}
  obstacles:
    - {name: board, points: [[5, 2], [5, 5]], nlos: {bias_min_m: 0.05, bias_mean_m: 0.3, extra_sigma_m: 0.1, loss_prob: 0.2, attenuation_db: 8}}
channel: {preset: hanyang, packet_loss: 0.02}
clock_defaults: {skew_ppm: random, offset_s: random, jitter_s: 0.45e-9}
bodies:
  - {id: walker, kind: person, trajectory: {type: line, from: [2, 3, 1.2], to: [8, 3, 1.2], speed_mps: 1.2, back_and_forth: true}}
anchors:
  - {id: M, role: master, position: [0.5, 0.5, 2.5]}
  - {id: A1, position: [9.5, 0.5, 2.5]}
  - {id: A2, position: [9.5, 7.5, 2.5]}
  - {id: A3, position: [0.5, 7.5, 2.5]}
tags:
  - {id: T1, on: walker, offset: [0.1, 0, 0.1]}
  - {id: T2, position: [7, 4, 1]}
protocol: {type: dtdoa, master: M, slot_s: 3e-3, pair_gap_s: 1.1e-3}
outputs: {truth_rate_hz: 50}
