# The built-in default mission: small, quick and easy to look at. The scout starts on the left
# and must reach the goal on the right, beyond a soft low-traversability ridge that it has to
# walk around, certifying every step with the documented default beta = 9 (3 sigma).
name: default
description: A 15 m x 10 m field, a soft ridge between start and goal, beta = 9.
seed: 7
grid: {nx: 60, ny: 40, resolution: 0.25, origin: [0.0, 0.0]}
terrain:
  type: features
  base: 1500
  ridges:
    - {from: [7.5, 4.2], to: [7.5, 12.0], amplitude: -900, width: 1.1}
  bumps:
    - {centre: [3.5, 8.5], amplitude: -700, width: 1.2}
    - {centre: [11.5, 1.5], amplitude: -650, width: 1.2}
    - {centre: [11.0, 7.5], amplitude: 250, width: 1.8}
scout: {start: [1.5, 5.0], speed: 0.5}
initial_safe: {radius: 0.4}
goal: [13.5, 6.0]
saegt:
  beta: 9
  L: auto                 # the terrain's proven Lipschitz bound ...
  lipschitz_margin: 1.1   # ... times 1.1
  h: 1000
  n_frontier: 10
  safe_update: one_hop
  kernel: {sigma_f: 400, lengthscale: 1.0, prior_mean: 1500}
sensor: {noise: 15, mode: subgoal, bootstrap: 8}
mission: {max_iterations: 400, control_dt: 0.1, goal_tolerance: 0.05}
pass: {reached_goal: true, max_unsafe_steps: 0, max_false_safe_cells: 0}
