# Navigation around a low-traversability zone (the paper's Sec. V, first navigation experiment):
# h = 1000 and beta = 3 used as the paper writes it (sqrt(beta) = 1.73 sigma, about 92 %
# two-sided, not the 99.7 % the paper states). The paper reports 210 iterations for its terrain.
name: paper_navigation_a
description: A 40 m x 40 m field; a soft band between start and goal; h = 1000, beta = 3.
seed: 11
grid: {nx: 80, ny: 80, resolution: 0.5, origin: [0.0, 0.0]}
terrain:
  type: features
  base: 1600
  ridges:
    - {from: [20.0, 9.0], to: [20.0, 45.0], amplitude: -1100, width: 2.2}
  bumps:
    - {centre: [9.0, 31.0], amplitude: -800, width: 2.5}
    - {centre: [30.0, 8.0], amplitude: -750, width: 2.5}
    - {centre: [31.0, 30.0], amplitude: 300, width: 4.0}
    - {centre: [12.0, 10.0], amplitude: 200, width: 3.0}
scout: {start: [5.0, 20.0], speed: 1.0}
initial_safe: {radius: 1.0}
goal: [35.0, 22.0]
saegt:
  beta: 3
  L: auto
  lipschitz_margin: 1.0
  h: 1000
  n_frontier: 20
  safe_update: one_hop
  kernel: {sigma_f: 450, lengthscale: 2.2, prior_mean: 1600}   # the soft bands are 2.2 m wide
sensor: {noise: 20, mode: subgoal, bootstrap: 10}
mission: {max_iterations: 2000, control_dt: 0.1, goal_tolerance: 0.05}
pass: {reached_goal: true, max_unsafe_steps: 0, max_false_safe_cells: 0}
