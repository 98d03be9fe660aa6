#!/usr/bin/env python3
"""Generate replay cases and their expected outputs with the shared reference oracle.

Development tool (not run by ctest, which must not need Python): the cases and the oracle's
outputs are committed under tests/data/oracle/ and checked by tests/unit/cli/replay_test.cpp.

    /usr/bin/python3 tests/oracle/make_cases.py ORACLE_DIR OUT_DIR

ORACLE_DIR is the directory holding saegt_oracle.py (the shared spec's oracle/). Measurements are
either taken where the oracle's own Algorithm 1 sends the robot (subgoal-driven, as in the paper)
or along a random walk near the start; the terrain is a sum of Gaussian bumps.
"""
import json
import math
import os
import sys

import numpy as np


def terrain_fn(bumps, base, scale):
    def f(x, y):
        v = base
        for (bx, by, a, w) in bumps:
            v += a * math.exp(-((x - bx) ** 2 + (y - by) ** 2) / (2 * w * w))
        return scale * v
    return f


def make_case(oracle, rng, name, nx, ny, res, origin, goal_mode, driver, steps,
              beta=4.0, options=None, scale=1.0, offset=0.0, batch_p=0.0, empty_p=0.0,
              centre_p=0.0, n_frontier=6, sn_rel=0.03, ell_cells=None, jitter=0.0,
              prior_mean=None):
    ox, oy = origin
    wx, wy = nx * res, ny * res
    bumps = []
    for _ in range(4):
        bumps.append((ox + rng.uniform(0, wx), oy + rng.uniform(0, wy), rng.uniform(-2.0, 0.4),
                      rng.uniform(0.15, 0.35) * max(wx, wy)))
    base = 1.0
    f0 = terrain_fn(bumps, base, 1.0)
    f = lambda x, y: offset + scale * f0(x, y)
    # numeric Lipschitz bound on the cell centres
    gmax = 0.0
    e = 1e-4 * res
    for iy in range(ny):
        for ix in range(nx):
            x, y = ox + (ix + 0.5) * res, oy + (iy + 0.5) * res
            gx = (f(x + e, y) - f(x - e, y)) / (2 * e)
            gy = (f(x, y + e) - f(x, y - e)) / (2 * e)
            gmax = max(gmax, math.hypot(gx, gy))
    L = 1.3 * gmax + 1e-9
    h = offset + scale * 0.3
    sigma_f = scale * rng.uniform(0.6, 1.2)
    ell = (ell_cells or rng.uniform(2.0, 5.0)) * res
    sn = sn_rel * sigma_f
    # start: the cell of the left half whose 3x3 neighbourhood is safest (its worst value)
    best, start = -1e300, None
    for iy in range(1, ny - 1):
        for ix in range(1, nx // 2):
            v = min(f(ox + (ix + dx + 0.5) * res, oy + (iy + dy + 0.5) * res)
                    for dx in (-1, 0, 1) for dy in (-1, 0, 1))
            if v > best:
                best, start = v, (ix, iy)
    s0 = []
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            ix, iy = start[0] + dx, start[1] + dy
            if 0 <= ix < nx and 0 <= iy < ny:
                s0.append(iy * nx + ix)
    s0_pts = [[ox + (start[0] + 0.5) * res, oy + (start[1] + 0.5) * res]]
    goal = None
    if goal_mode == "goal":
        goal = [ox + rng.uniform(0.6, 0.95) * wx, oy + rng.uniform(0.6, 0.95) * wy]
    case = {
        "meta": {"name": name, "generator": "tests/oracle/make_cases.py", "driver": driver},
        "grid": {"nx": nx, "ny": ny, "resolution": res, "origin": [ox, oy]},
        "kernel": {"sigma_f": sigma_f, "lengthscale": ell, "sigma_noise": sn,
                   "prior_mean": offset + scale * 1.0 if prior_mean is None else prior_mean,
                   "jitter": jitter},
        "beta": beta, "L": L, "h": h, "n_frontier": n_frontier, "goal": goal,
        "initial_safe": s0[:-1] + s0_pts,
        "measurements": [],
    }
    if options:
        case["options"] = options
    # drive
    orc = oracle.SaegtOracle(case)
    pos = np.array(s0_pts[0])
    for t in range(steps):
        sub = orc.begin_step()
        u = rng.uniform()
        count = 0 if u < empty_p else (int(rng.integers(2, 4)) if u < empty_p + batch_p else 1)
        batch = []
        for _ in range(count):
            if driver == "subgoal" and sub is not None:
                p = np.array([sub["x"], sub["y"]]) + rng.normal(0, 0.2 * res, 2)
            else:
                ang = rng.uniform(0, 2 * math.pi)
                p = pos + 0.7 * res * np.array([math.cos(ang), math.sin(ang)])
            if rng.uniform() < centre_p:
                ix = math.floor((p[0] - ox) / res)
                iy = math.floor((p[1] - oy) / res)
                p = np.array([ox + (ix + 0.5) * res, oy + (iy + 0.5) * res])
            p[0] = min(max(p[0], ox + 1e-6), ox + wx - 1e-6)
            p[1] = min(max(p[1], oy + 1e-6), oy + wy - 1e-6)
            pos = p
            batch.append([float(p[0]), float(p[1]), float(f(p[0], p[1]) + rng.normal(0, sn))])
        if count == 1 and rng.uniform() < 0.8:
            case["measurements"].append(batch[0])
        else:
            case["measurements"].append(batch)
        orc.observe(batch)
    return case


def main():
    oracle_dir, out_dir = sys.argv[1], sys.argv[2]
    sys.path.insert(0, oracle_dir)
    import saegt_oracle as oracle
    os.makedirs(out_dir, exist_ok=True)
    rng = np.random.default_rng(20261214)
    specs = [
        ("o01_goal_subgoal_24x20", dict(nx=24, ny=20, res=0.5, origin=(0, 0), goal_mode="goal",
                                        driver="subgoal", steps=40, beta=3.0)),
        ("o02_goal_subgoal_30x30", dict(nx=30, ny=30, res=0.4, origin=(-6, -6), goal_mode="goal",
                                        driver="subgoal", steps=60, beta=9.0)),
        ("o03_goal_walk_20x28", dict(nx=20, ny=28, res=0.5, origin=(2.5, -1.25),
                                     goal_mode="goal", driver="walk", steps=35)),
        ("o04_goal_subgoal_40x32", dict(nx=40, ny=32, res=0.25, origin=(0, 0), goal_mode="goal",
                                        driver="subgoal", steps=50, n_frontier=10)),
        ("o05_free_subgoal_24x24", dict(nx=24, ny=24, res=0.5, origin=(0, 0), goal_mode="free",
                                        driver="subgoal", steps=40)),
        ("o06_free_subgoal_32x20", dict(nx=32, ny=20, res=0.5, origin=(-8, 3), goal_mode="free",
                                        driver="subgoal", steps=45, beta=9.0)),
        ("o07_free_walk_18x18", dict(nx=18, ny=18, res=1.0, origin=(0, 0), goal_mode="free",
                                     driver="walk", steps=30)),
        ("o08_batches_goal_26x22", dict(nx=26, ny=22, res=0.5, origin=(0, 0), goal_mode="goal",
                                        driver="subgoal", steps=35, batch_p=0.5)),
        ("o09_batches_free_walk_20x20", dict(nx=20, ny=20, res=0.5, origin=(1, 1),
                                             goal_mode="free", driver="walk", steps=30,
                                             batch_p=0.6, empty_p=0.1)),
        ("o10_origin_far_goal_24x24", dict(nx=24, ny=24, res=0.5, origin=(-123.4, 56.7),
                                           goal_mode="goal", driver="subgoal", steps=40)),
        ("o11_origin_offcell_free_22x26", dict(nx=22, ny=26, res=0.3, origin=(0.17, -4.41),
                                               goal_mode="free", driver="subgoal", steps=40)),
        ("o12_paper_h1000_goal_30x30", dict(nx=30, ny=30, res=1.0, origin=(0, 0),
                                            goal_mode="goal", driver="subgoal", steps=60,
                                            scale=600.0, offset=820.0, beta=3.0)),
        ("o13_paper_h1000_free_28x24", dict(nx=28, ny=24, res=1.0, origin=(0, 0),
                                            goal_mode="free", driver="subgoal", steps=50,
                                            scale=500.0, offset=850.0, beta=3.0)),
        ("o14_paper_h1000_batches_24x24", dict(nx=24, ny=24, res=0.5, origin=(-3, -3),
                                               goal_mode="goal", driver="walk", steps=40,
                                               scale=800.0, offset=760.0, batch_p=0.4)),
        ("o15_closure_goal_26x26", dict(nx=26, ny=26, res=0.5, origin=(0, 0), goal_mode="goal",
                                        driver="subgoal", steps=40,
                                        options={"safe_update": "closure"})),
        ("o16_closure_free_30x22", dict(nx=30, ny=22, res=0.5, origin=(-2, 0), goal_mode="free",
                                        driver="subgoal", steps=40,
                                        options={"safe_update": "closure"})),
        ("o17_linear_goal_24x24", dict(nx=24, ny=24, res=0.5, origin=(0, 0), goal_mode="goal",
                                       driver="subgoal", steps=40, beta=2.0,
                                       options={"beta_convention": "linear"})),
        ("o18_linear_free_20x30", dict(nx=20, ny=30, res=0.5, origin=(0, 0), goal_mode="free",
                                       driver="walk", steps=35, beta=3.0,
                                       options={"beta_convention": "linear"})),
        ("o19_closure_linear_h1000_26x26", dict(nx=26, ny=26, res=1.0, origin=(10, 10),
                                                goal_mode="goal", driver="subgoal", steps=50,
                                                scale=700.0, offset=800.0, beta=2.0,
                                                options={"safe_update": "closure",
                                                         "beta_convention": "linear"})),
        ("o20_record_steps_batches_16x14", dict(nx=16, ny=14, res=0.5, origin=(-1, 2),
                                                goal_mode="goal", driver="subgoal", steps=25,
                                                batch_p=0.4, empty_p=0.1,
                                                options={"record_steps": True})),
        ("o21_large_short_lengthscale_60x60", dict(nx=60, ny=60, res=0.5, origin=(0, 0),
                                                   goal_mode="goal", driver="subgoal", steps=60,
                                                   ell_cells=1.3)),
        ("o22_fine_grid_50x40", dict(nx=50, ny=40, res=0.2, origin=(-5, -4), goal_mode="free",
                                     driver="subgoal", steps=50, ell_cells=2.5)),
        ("o23_zero_noise_jitter_20x20", dict(nx=20, ny=20, res=0.5, origin=(0, 0),
                                             goal_mode="goal", driver="subgoal", steps=30,
                                             sn_rel=0.0, jitter=1e-6)),
        ("o24_nfrontier1_centres_22x22", dict(nx=22, ny=22, res=0.5, origin=(0, 0),
                                              goal_mode="goal", driver="subgoal", steps=40,
                                              n_frontier=1, centre_p=0.7)),
        ("o25_prior_mean_zero_20x24", dict(nx=20, ny=24, res=0.5, origin=(0, 0),
                                           goal_mode="goal", driver="subgoal", steps=40,
                                           prior_mean=0.0, beta=9.0)),
        ("o26_unsafe_start_clamped_20x20", dict(nx=20, ny=20, res=0.5, origin=(0, 0),
                                                goal_mode="goal", driver="walk", steps=30,
                                                offset=-0.65)),
    ]
    for name, kw in specs:
        case = make_case(oracle, rng, name, **kw)
        out = oracle.run(case)
        with open(os.path.join(out_dir, name + ".json"), "w") as fcase:
            json.dump(case, fcase)
        oracle.dump(out, os.path.join(out_dir, name + ".expected.json"))
        last = out["history"][-1]
        print("%-36s |S|=%4d |G|=%4d sub=%s empty=%d" % (name, last["n_safe"], last["n_frontier"],
                                                      last["subgoal_index"],
                                                      last["n_empty_intersections"]))


if __name__ == "__main__":
    main()
