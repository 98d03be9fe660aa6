# Goal-free exploration (the paper's Fig. "overall exploration progression"): with no goal the
# scout samples the widest frontier interval and maps the terrain. h = 1000, beta = 3.
name: paper_exploration
description: A 30 m x 30 m field with soft patches, no goal; h = 1000, beta = 3.
seed: 13
grid: {nx: 60, ny: 60, resolution: 0.5, origin: [0.0, 0.0]}
terrain:
  type: features
  base: 1600
  bumps:
    - {centre: [8.0, 22.0], amplitude: -900, width: 2.5}
    - {centre: [22.0, 9.0], amplitude: -850, width: 2.5}
    - {centre: [21.0, 22.0], amplitude: -800, width: 2.0}
    - {centre: [6.0, 7.0], amplitude: 250, width: 3.0}
scout: {start: [15.0, 15.0], speed: 1.0}
initial_safe: {radius: 1.0}
goal: null
saegt:
  beta: 3
  L: auto
  lipschitz_margin: 1.0
  h: 1000
  n_frontier: 20
  safe_update: one_hop
  kernel: {sigma_f: 450, lengthscale: 2.5, prior_mean: 1600}
sensor: {noise: 20, mode: subgoal, bootstrap: 10}
mission: {max_iterations: 300, control_dt: 0.1}
pass: {max_unsafe_steps: 0, max_false_safe_cells: 0, min_certified_fraction: 0.5}
