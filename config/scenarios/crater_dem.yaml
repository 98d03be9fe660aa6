# A mission on a digital elevation model: the scout crosses a 16 m x 12 m patch of Mars-like
# ground from a GeoTIFF DTM (terrain/crater_dem.tif, made by terrain/make_crater_dem.sh),
# around a 0.7 m deep crater and two mounds, to a goal on the far side. Traversability comes
# from GDAL's slope and roughness of the elevations (sim::DemTraversability); the corner without
# elevation data is untraversable.
name: crater_dem
description: A GeoTIFF DEM (16 m x 12 m, 0.25 m pixels), a crater between start and goal, beta = 9.
seed: 11
grid: {nx: 64, ny: 48, resolution: 0.25, origin: [0.0, 0.0]}
terrain:
  type: dem
  file: terrain/crater_dem.tif
  # The map frame's (0, 0) is the DEM's south-west corner (the default; DEM metres otherwise).
  traversability:
    base: 1500        # f of flat, smooth ground
    per_degree: 25    # f lost per degree of slope
    per_metre: 2000   # f lost per metre of roughness (the range of a 3x3 window)
    floor: 0
    nodata: 0         # no elevation: untraversable (below h)
    max_gradient: 400 # f rises at most 400 per metre between pixels (lowered where faster)
scout: {start: [1.5, 6.0], speed: 0.5}
initial_safe: {radius: 0.4}
goal: [14.5, 6.0]
saegt:
  beta: 9
  L: auto                 # the field's proven Lipschitz bound ...
  lipschitz_margin: 1.1   # ... times 1.1
  h: 1000
  n_frontier: 10
  safe_update: one_hop
  kernel: {sigma_f: 400, lengthscale: 1.0, prior_mean: 1500}
sensor: {noise: 15, mode: subgoal, bootstrap: 8}
mission: {max_iterations: 400, control_dt: 0.1, goal_tolerance: 0.05}
pass: {reached_goal: true, max_unsafe_steps: 0, max_false_safe_cells: 0}
