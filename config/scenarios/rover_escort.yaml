# Rover escort: the default field with a wheeled rover. Its science goal lies on the right,
# behind a soft low-traversability ridge. The scout starts beside the rover on the known-safe
# landing site (initial_safe), explores towards the rover's goal and certifies the ground
# (beta = 9), room for the rover's footprint at its goal included (a waypoint), then walks on to a
# lookout 0.75 m beyond it, out of the rover's way. The rover waits until its goal is certified,
# then plans the exact shortest path inside the certified polygon (its footprint, radius 0.2 m +
# 0.05 m margin, must stay inside, and clear of the scout's body) and drives around the ridge.
# The simulator counts contacts between the two bodies; any fails the mission.
name: rover_escort
description: The default field, a rover escorted around a soft ridge to its goal.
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
scout: {start: [2.0, 5.0], speed: 0.5, body_radius: 0.2}
initial_safe: {radius: 0.9}   # the landing site: the rover stands on it too
goal: [14.25, 6.0]       # the scout's lookout; the rover's goal is its waypoint
rover:
  start: [1.5, 5.0]
  heading: 0.0
  goal: [13.5, 6.0]
  radius: 0.2
  margin: 0.05
  speed: 0.4
  turn_rate: 1.0
  turning_radius: 0        # turns in place (> 0: Reeds-Shepp plans)
  planner: exact           # the exact shortest path (OMPL BIT* when turning_radius > 0)
  plan_time: 0.5
  stale_after: 10
saegt:
  beta: 9
  L: auto                 # the terrain's proven Lipschitz bound ...
  lipschitz_margin: 1.1   # ... times 1.1
  h: 1000
  n_frontier: 10
  safe_update: one_hop
  kernel: {sigma_f: 400, lengthscale: 1.0, prior_mean: 1500}
sensor: {noise: 15, mode: subgoal, bootstrap: 16}  # the landing site is well sampled
mission: {max_iterations: 400, control_dt: 0.1, goal_tolerance: 0.05}
pass: {reached_goal: true, max_unsafe_steps: 0, max_false_safe_cells: 0, rover_reached_goal: true,
       max_rover_unsafe_steps: 0}
