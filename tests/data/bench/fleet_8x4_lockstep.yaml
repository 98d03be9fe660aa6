# The lockstep rate bench of issue 17 (bench_dds LockstepFleet): 8 scouts and 4 rovers on one
# 20 m x 12 m field with two soft ridges, 1500 ticks (150 s of simulated time at 0.1 s). The scouts
# share their readings (one certificate for the fleet, docs/fleets.md) and walk east to goals of
# their own; each rover waits until a path to its goal is certified, then drives it inside the
# certified polygon, clear of every other agent.
name: fleet_8x4_lockstep
description: Eight scouts and four rovers for 150 s of simulated time (the lockstep rate bench).
seed: 11
grid: {nx: 80, ny: 48, resolution: 0.25, origin: [0.0, 0.0]}
terrain:
  type: features
  base: 1500
  ridges:
    - {from: [8.0, 0.0], to: [8.0, 3.5], amplitude: -900, width: 0.8}
    - {from: [8.0, 8.5], to: [8.0, 12.0], amplitude: -900, width: 0.8}
  bumps:
    - {centre: [4.0, 9.5], amplitude: -700, width: 1.2}
    - {centre: [13.5, 2.5], amplitude: -650, width: 1.2}
    - {centre: [13.5, 9.0], amplitude: -650, width: 1.2}
    - {centre: [12.0, 6.0], amplitude: 250, width: 1.8}
scouts:
  - {id: s0, start: [2.5, 4.0], speed: 0.5, body_radius: 0.2, goal: [16.0, 2.0]}
  - {id: s1, start: [2.5, 4.6], speed: 0.5, body_radius: 0.2, goal: [17.0, 3.2]}
  - {id: s2, start: [2.5, 5.2], speed: 0.5, body_radius: 0.2, goal: [18.0, 4.4]}
  - {id: s3, start: [2.5, 5.8], speed: 0.5, body_radius: 0.2, goal: [16.0, 5.6]}
  - {id: s4, start: [2.5, 6.4], speed: 0.5, body_radius: 0.2, goal: [17.0, 6.8]}
  - {id: s5, start: [2.5, 7.0], speed: 0.5, body_radius: 0.2, goal: [18.0, 8.0]}
  - {id: s6, start: [2.5, 7.6], speed: 0.5, body_radius: 0.2, goal: [16.0, 9.2]}
  - {id: s7, start: [2.5, 8.2], speed: 0.5, body_radius: 0.2, goal: [17.0, 10.4]}
initial_safe: {radius: 0.6}
goal: null
rovers:
  - {id: r0, start: [1.0, 4.3], heading: 0.0, goal: [12.0, 3.0], radius: 0.2, margin: 0.05, speed: 0.4, turn_rate: 1.0, stale_after: 10}
  - {id: r1, start: [1.0, 5.5], heading: 0.0, goal: [13.0, 5.0], radius: 0.2, margin: 0.05, speed: 0.4, turn_rate: 1.0, stale_after: 10}
  - {id: r2, start: [1.0, 6.7], heading: 0.0, goal: [14.0, 7.0], radius: 0.2, margin: 0.05, speed: 0.4, turn_rate: 1.0, stale_after: 10}
  - {id: r3, start: [1.0, 7.9], heading: 0.0, goal: [15.0, 9.0], radius: 0.2, margin: 0.05, speed: 0.4, turn_rate: 1.0, stale_after: 10}
fleet: {subgoal_spacing: 2}   # cells between one scout's subgoal and another's
saegt:
  beta: 9
  L: auto                 # the terrain's proven Lipschitz bound ...
  lipschitz_margin: 1.1   # ... times 1.1
  h: 1000
  n_frontier: 10
  safe_update: one_hop
  kernel: {sigma_f: 400, lengthscale: 1.0, prior_mean: 1500}
sensor: {noise: 15, mode: subgoal, bootstrap: 24}
mission: {max_iterations: 400, control_dt: 0.1, goal_tolerance: 0.05, max_sim_time: 150}
# A rate bench, not a mission to finish: within 150 s not every rover's goal is certified. The
# criteria are the safety ones.
pass: {reached_goal: false, rover_reached_goal: false, max_unsafe_steps: 0, max_false_safe_cells: 0,
       max_rover_unsafe_steps: 0, max_contacts: 0}
