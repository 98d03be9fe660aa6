# Corridor yield: two agents and one neck. A wall of soft ground (two low-traversability ridges)
# crosses the field; the only way through is a neck about a metre wide. The scout and the rover
# land side by side on the known-safe site (initial_safe) west of the wall. The scout explores
# through the neck and certifies the rover's goal east of it (a waypoint, with room for the
# rover's footprint), then walks back through the neck to its lookout beside the entrance. The
# neck is too narrow for the rover (radius 0.3 m + 0.05 m margin) to pass the scout's body, so
# the rover must wait for the scout to leave it: its planner finds no path past the scout
# ("waiting for an agent to clear the way") and, if it has already driven into the neck when the
# scout comes back, it gives way, backing out along the way it came. The scout's planners keep
# clear of the rover too. The simulator counts contacts between the bodies; any fails the mission.
name: corridor_yield
description: A rover that must wait for the scout to leave a narrow neck.
seed: 7
grid: {nx: 48, ny: 32, resolution: 0.25, origin: [0.0, 0.0]}
terrain:
  type: features
  base: 1500
  ridges:
    - {from: [6.0, -2.0], to: [6.0, 1.9], amplitude: -900, width: 1.1}
    - {from: [6.0, 6.1], to: [6.0, 10.0], amplitude: -900, width: 1.1}
scout: {start: [2.25, 4.0], speed: 0.5, body_radius: 0.2, agent_margin: 0.1}
initial_safe: {radius: 0.9}   # the landing site: the rover stands on it too
goal: [3.0, 5.75]             # the scout's lookout; the rover's goal is its waypoint
rover:
  start: [1.75, 4.0]
  heading: 0.0
  goal: [10.0, 4.0]           # east of the neck
  radius: 0.3
  margin: 0.05
  agent_margin: 0.1
  speed: 0.4
  turn_rate: 1.0
  turning_radius: 0           # turns in place (it can back out of the neck)
  planner: exact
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
mission: {max_iterations: 400, max_sim_time: 900, control_dt: 0.1, goal_tolerance: 0.05}
pass: {reached_goal: true, max_unsafe_steps: 0, max_false_safe_cells: 0, rover_reached_goal: true,
       max_rover_unsafe_steps: 0, max_contacts: 0}
