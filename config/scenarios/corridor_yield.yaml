# Corridor yield: two agents, one narrow corridor. The scout and the rover land side by side
# (initial_safe is the landing site). The scout explores through a 1.4 m corridor between two
# soft ridges, certifies room for the rover at the rover's goal beyond it (a waypoint), then
# walks back through the corridor to its lookout beside the entrance. The rover may drive once its
# goal is certified, but the scout is then coming back through the corridor, which is too narrow
# for both bodies: the rover must wait (its planner finds no path around the scout; its shield
# stops it short of the scout's reach) until the scout has left the corridor, and then drive
# through. The simulator counts contacts between the bodies; any fails the mission.
name: corridor_yield
description: A rover that must wait for the scout to leave a narrow corridor.
seed: 3
grid: {nx: 48, ny: 32, resolution: 0.25, origin: [0.0, 0.0]}
terrain:
  type: features
  base: 1500
  ridges:
    - {from: [5.0, 2.6], to: [8.0, 2.6], amplitude: -1100, width: 0.4}
    - {from: [5.0, 5.4], to: [8.0, 5.4], amplitude: -1100, width: 0.4}
scout: {start: [2.5, 4.0], speed: 0.5, body_radius: 0.2}
initial_safe: {radius: 1.1}  # the landing site: the rover stands on it too
goal: [3.75, 6.25]        # the scout's lookout beside the corridor entrance
rover:
  start: [1.75, 4.0]
  heading: 0.0
  goal: [10.0, 4.0]       # beyond the corridor: the scout's waypoint
  radius: 0.2
  margin: 0.05
  speed: 0.4
  turn_rate: 1.0
  turning_radius: 0
  planner: exact
  stale_after: 10
saegt:
  beta: 9
  L: auto
  lipschitz_margin: 1.1
  h: 1000
  n_frontier: 10
  safe_update: one_hop
  kernel: {sigma_f: 400, lengthscale: 1.0, prior_mean: 1500}
sensor: {noise: 15, mode: subgoal, bootstrap: 16}
mission: {max_iterations: 500, control_dt: 0.1, goal_tolerance: 0.05}
pass: {reached_goal: true, max_unsafe_steps: 0, max_false_safe_cells: 0, rover_reached_goal: true,
       max_rover_unsafe_steps: 0, max_contacts: 0}
