# Fleet survey: three scouts and two rovers share one landing site on a field with two soft
# ridges. Every scout's readings go into every scout's map (shared measurements, docs/fleets.md),
# so the fleet certifies one certificate; the scouts keep their subgoals apart. Scout north
# certifies room at rover north's science goal (a waypoint) and walks on to a lookout beyond it;
# scout south does the same for rover south; scout centre surveys the gap between the ridges and
# stops at a lookout on the far side. Each rover waits until a path to its goal is certified,
# then drives it inside the certified polygon, clear of every other agent. The simulator counts
# contacts between any two bodies; any fails the mission.
name: fleet_survey
description: Three scouts certify the ground for two rovers with their own science goals.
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
  - {id: scout_north, start: [2.0, 7.0], speed: 0.5, body_radius: 0.2,
     waypoints: [[17.0, 9.5]], goal: [18.5, 10.5]}
  - {id: scout_centre, start: [2.0, 6.0], speed: 0.5, body_radius: 0.2, goal: [16.0, 6.0]}
  - {id: scout_south, start: [2.0, 5.0], speed: 0.5, body_radius: 0.2,
     waypoints: [[17.0, 2.5]], goal: [18.5, 1.5]}
initial_safe: {radius: 0.9}   # a disc around every scout's and rover's start: the landing site
goal: null
rovers:
  - {id: rover_north, start: [1.25, 6.5], heading: 0.0, goal: [17.0, 9.5], radius: 0.2,
     margin: 0.05, speed: 0.4, turn_rate: 1.0, stale_after: 10}
  - {id: rover_south, start: [1.25, 5.5], heading: 0.0, goal: [17.0, 2.5], radius: 0.2,
     margin: 0.05, speed: 0.4, turn_rate: 1.0, stale_after: 10}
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
mission: {max_iterations: 400, control_dt: 0.1, goal_tolerance: 0.05}
pass: {reached_goal: true, max_unsafe_steps: 0, max_false_safe_cells: 0, rover_reached_goal: true,
       max_rover_unsafe_steps: 0, max_contacts: 0}
