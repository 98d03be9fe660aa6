# Navigation around a longer, hooked low-traversability zone (the paper's second navigation
# experiment, 461 iterations there): the direct way is closed and the detour passes a narrow
# corridor. h = 1000, beta = 3 as the paper writes it.
name: paper_navigation_b
description: A 40 m x 40 m field; a hooked soft band forces a long detour; h = 1000, beta = 3.
seed: 12
grid: {nx: 80, ny: 80, resolution: 0.5, origin: [0.0, 0.0]}
terrain:
  type: features
  base: 1600
  ridges:
    - {from: [20.0, -5.0], to: [20.0, 28.0], amplitude: -1100, width: 2.2}
    - {from: [20.0, 28.0], to: [9.0, 28.0], amplitude: -1100, width: 2.2}
  bumps:
    - {centre: [30.0, 33.0], amplitude: -800, width: 2.5}
    - {centre: [8.0, 12.0], amplitude: -700, width: 2.5}
    - {centre: [31.0, 14.0], amplitude: 250, width: 4.0}
scout: {start: [6.0, 20.0], speed: 1.0}
initial_safe: {radius: 1.0}
goal: [34.0, 12.0]
saegt:
  beta: 3
  L: auto
  lipschitz_margin: 1.0
  h: 1000
  n_frontier: 20
  safe_update: one_hop
  kernel: {sigma_f: 450, lengthscale: 2.2, prior_mean: 1600}   # the soft bands are 2.2 m wide
sensor: {noise: 20, mode: subgoal, bootstrap: 10}
mission: {max_iterations: 3000, control_dt: 0.1, goal_tolerance: 0.05}
pass: {reached_goal: true, max_unsafe_steps: 0, max_false_safe_cells: 0}
