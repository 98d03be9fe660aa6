#!/usr/bin/env python3
"""`saegt replay` written in numpy, twice: the baselines the C++ core is timed against.

    /usr/bin/python3 tests/bench/numpy_replay.py --gp dense|incremental CASE.json -o OUT.json

Both variants run Algorithm 1 with the conventions of docs/ (and ../shared/spec/replay.md) and
write the replay output (mu, sigma, lower, upper, safe, frontier, g, safe_indices,
frontier_indices, subgoal, history), so the shared spec's compare.py checks them against the
oracle like `saegt replay`. They differ only in the GP:

* dense ("SafeOpt-style"): after every time step the posterior on all |D| cells is recomputed
  from scratch: K = k(X, X) + sigma_n^2 I, its Cholesky factor, then mu = m0 + k(D, X) K^-1 y and
  sigma^2 = sigma_f^2 - |L^-1 k(X, D)|^2 column by column (BLAS matrix products). O(n^3 + n^2 |D|)
  per step.
* incremental: what a careful numpy user writes. It keeps V = L^-1 k(X, D) (n x |D|) and the
  Cholesky factor, and appends one row per measurement: l = L^-1 k(X, x_n) (a triangular solve),
  d = sqrt(k(x_n, x_n) + sigma_n^2 - |l|^2), v = (k(x_n, D) - l^T V) / d, then mu += v z_n and
  sigma^2 -= v^2 (one BLAS gemv). O(n^2 + n |D|) per measurement.

The safe set, the expanders and the subgoal are the same code in both and vectorised the way a
numpy user would: the safe set and the frontier walk the disc of cell offsets ring by ring
outward from the cells concerned (one array operation per ring, a cell leaving once it cannot
reach the next ring or, for the frontier, has found an unsafe cell), so a step costs
O(cells x offsets reached) rather than the oracle's O(|D|^2) distance matrices; the final g of
every cell is a sum filter over the offsets on the window the bounds reach.
--timing prints the seconds spent in the GP and in the rest on stderr.
"""
import argparse
import json
import math
import sys
import time

import numpy as np


def as_batches(measurements):
    out = []
    for m in measurements:
        if len(m) == 0:
            out.append(np.zeros((0, 3)))
        elif isinstance(m[0], (list, tuple)):
            out.append(np.asarray(m, float).reshape(-1, 3))
        else:
            out.append(np.asarray([m], float))
    return out


class DenseGP:
    def __init__(self, kern, centres):
        self.sf2 = float(kern["sigma_f"]) ** 2
        self.s = 0.5 / float(kern["lengthscale"]) ** 2
        self.diag = float(kern["sigma_noise"]) ** 2 + float(kern.get("jitter", 0.0))
        self.m0 = float(kern.get("prior_mean", 0.0))
        self.D = centres
        self.X = np.zeros((0, 2))
        self.y = np.zeros(0)

    def k(self, A, B):
        # |a - b|^2 = |a|^2 + |b|^2 - 2 a.b, the cross term by BLAS
        d2 = (A * A).sum(1)[:, None] + (B * B).sum(1)[None, :] - 2.0 * (A @ B.T)
        return self.sf2 * np.exp(-self.s * np.maximum(d2, 0.0))

    def add(self, pts, vals):
        self.X = np.vstack((self.X, pts))
        self.y = np.concatenate((self.y, vals))

    def posterior(self):
        n = self.X.shape[0]
        if n == 0:
            return np.full(len(self.D), self.m0), np.full(len(self.D), self.sf2)
        K = self.k(self.X, self.X) + self.diag * np.eye(n)
        Linv = np.linalg.inv(np.linalg.cholesky(K))    # numpy has no triangular solve
        V = Linv @ self.k(self.X, self.D)              # L^-1 k(X, D), n x |D| (BLAS gemm)
        a = Linv @ (self.y - self.m0)                  # L^-1 (y - m0)
        return self.m0 + V.T @ a, self.sf2 - np.einsum("ij,ij->j", V, V)


class IncrementalGP(DenseGP):
    def __init__(self, kern, centres):
        super().__init__(kern, centres)
        self.cap = 64
        self.Linv = np.zeros((self.cap, self.cap))  # L^-1, grown a row at a time
        self.V = np.zeros((self.cap, len(centres)))
        self.z = np.zeros(self.cap)
        self.n = 0
        self.mu = np.full(len(centres), self.m0)
        self.var = np.full(len(centres), self.sf2)

    def _grow(self):
        cap = 2 * self.cap
        Linv = np.zeros((cap, cap))
        Linv[:self.cap, :self.cap] = self.Linv
        V = np.zeros((cap, self.V.shape[1]))
        V[:self.cap] = self.V
        z = np.zeros(cap)
        z[:self.cap] = self.z
        self.Linv, self.V, self.z, self.cap = Linv, V, z, cap

    def add(self, pts, vals):
        for p, yv in zip(pts, vals):
            if self.n == self.cap:
                self._grow()
            n = self.n
            kx = self.k(self.X, p[None, :])[:, 0] if n else np.zeros(0)
            l = self.Linv[:n, :n] @ kx if n else np.zeros(0)  # L^-1 k(X, x_n), O(n^2)
            d2 = self.sf2 + self.diag - l @ l
            if not d2 > 1e-13 * self.sf2:
                continue
            d = math.sqrt(d2)
            zn = (yv - self.m0 - l @ self.z[:n]) / d
            v = (self.k(p[None, :], self.D)[0] - l @ self.V[:n]) / d
            # the new row of L^-1: [-l^T L^-1 / d, 1 / d]
            self.Linv[n, :n] = -(l @ self.Linv[:n, :n]) / d
            self.Linv[n, n] = 1.0 / d
            self.V[n] = v
            self.z[n] = zn
            self.mu += v * zn
            self.var -= v * v
            self.X = np.vstack((self.X, p[None, :]))
            self.n += 1

    def posterior(self):
        return self.mu, self.var


def disc_offsets(reach):
    """Cell offsets (dy, dx) with distance <= reach cells, and their distances (cells)."""
    r = int(math.floor(reach))
    dy, dx = np.mgrid[-r:r + 1, -r:r + 1]
    d = np.hypot(dx, dy)
    keep = d <= reach
    return dy[keep], dx[keep], d[keep]


class Replay:
    def __init__(self, case, gp_kind):
        g = case["grid"]
        self.nx, self.ny, self.res = int(g["nx"]), int(g["ny"]), float(g["resolution"])
        self.ox, self.oy = (float(v) for v in g.get("origin", [0.0, 0.0]))
        k = np.arange(self.nx * self.ny)
        self.cx = self.ox + (k % self.nx + 0.5) * self.res
        self.cy = self.oy + (k // self.nx + 0.5) * self.res
        centres = np.column_stack((self.cx, self.cy))
        self.gp = (DenseGP if gp_kind == "dense" else IncrementalGP)(case["kernel"], centres)
        opt = case.get("options") or {}
        beta = float(case["beta"])
        self.a = math.sqrt(beta) if opt.get("beta_convention", "sqrt") == "sqrt" else beta
        self.closure = opt.get("safe_update", "one_hop") == "closure"
        self.Lc, self.h = float(case["L"]), float(case["h"])
        self.n_frontier = int(case["n_frontier"])
        self.goal = None if case.get("goal") is None else np.asarray(case["goal"], float)
        shape = (self.ny, self.nx)
        S = np.zeros(shape, bool)
        for item in case["initial_safe"]:
            if isinstance(item, (list, tuple)):
                ix = int(math.floor((item[0] - self.ox) / self.res))
                iy = int(math.floor((item[1] - self.oy) / self.res))
                S[iy, ix] = True
            else:
                S.flat[int(item)] = True
        self.S = S
        self.lo = np.full(shape, -np.inf)
        self.hi = np.full(shape, np.inf)
        self.lo[S] = self.h
        self.c_lo = np.full(shape, -np.inf)
        self.c_hi = np.full(shape, np.inf)
        self.mu = np.full(shape, self.gp.m0)
        self.sigma = np.full(shape, math.sqrt(self.gp.sf2))
        self.t = 0
        self.history = []
        self.gp_seconds = 0.0

    def window(self, mask, reach):
        ys, xs = np.nonzero(mask)
        r = int(math.ceil(reach))
        return (max(0, ys.min() - r), min(self.ny, ys.max() + r + 1),
                max(0, xs.min() - r), min(self.nx, xs.max() + r + 1))

    def rings(self, ys, xs, bound):
        """Ring by ring outward (one ring of disc offsets per array operation), the cells z that
        the cells (ys, xs) with bounds `bound` reach: bound - L d(x, z) >= h. Yields, for the
        cells still searching (mask `keep` over ys, which the caller may clear to stop a cell),
        z's rows and columns (cells x offsets), the reach mask ok and the offsets' distances. A
        cell stops once it cannot reach the next ring."""
        keep = np.ones(ys.size, bool)
        reach = (bound.max() - self.h) / (self.Lc * self.res) if bound.size else 0.0
        reach = min(reach, self.nx + self.ny) if np.isfinite(reach) else self.nx + self.ny
        dy, dx, d = disc_offsets(reach)
        ring = np.floor(d).astype(int)
        Lr = self.Lc * self.res
        for r in range(ring.max() + 1 if ring.size else 0):
            keep &= bound - Lr * r >= self.h
            if not keep.any():
                return
            sel = ring == r
            zy = ys[keep][:, None] + dy[sel][None, :]
            zx = xs[keep][:, None] + dx[sel][None, :]
            ok = (zy >= 0) & (zy < self.ny) & (zx >= 0) & (zx < self.nx)
            ok &= bound[keep][:, None] - Lr * d[sel][None, :] >= self.h
            yield zy, zx, ok, d[sel], keep

    def safe_pass(self, S):
        """{x : max over s in S of l(s) - L d(s, x) >= h}."""
        src = S & (self.lo >= self.h)
        out = np.zeros_like(S)
        if not src.any():
            return out
        ys, xs = np.nonzero(src)
        for zy, zx, ok, _, _ in self.rings(ys, xs, self.lo[ys, xs]):
            out[zy[ok], zx[ok]] = True
        return out

    def expansion_counts(self, rows):
        """g(x) = |{z unsafe : u(x) - L d(x, z) >= h}| for the cells x in `rows` (a mask)."""
        g = np.zeros(self.S.shape, np.int64)
        cand = rows & (self.hi >= self.h)
        if not cand.any():
            return g
        reach = (self.hi[cand].max() - self.h) / (self.Lc * self.res)
        if not np.isfinite(reach):
            reach = self.nx + self.ny
        y0, y1, x0, x1 = self.window(cand, 0)
        H, W = y1 - y0, x1 - x0
        u = self.hi[y0:y1, x0:x1]
        unsafe = ~self.S
        acc = np.zeros((H, W), np.int64)
        for dy, dx, d in zip(*disc_offsets(min(reach, self.nx + self.ny))):
            # z = x + (dy, dx) must be inside the grid
            zy0, zy1 = max(y0 + dy, 0), min(y1 + dy, self.ny)
            zx0, zx1 = max(x0 + dx, 0), min(x1 + dx, self.nx)
            if zy0 >= zy1 or zx0 >= zx1:
                continue
            z = unsafe[zy0:zy1, zx0:zx1]
            xs = (slice(zy0 - dy - y0, zy1 - dy - y0), slice(zx0 - dx - x0, zx1 - dx - x0))
            acc[xs] += z & (u[xs] - self.Lc * self.res * d >= self.h)
        g[y0:y1, x0:x1] = acc
        g[~rows] = 0
        return g

    def expanders(self, S):
        """The frontier: cells x of S with some unsafe z, u(x) - L d(x, z) >= h. Offsets are
        tried ring by ring outward and a cell leaves the search once it has one or cannot reach
        the next ring."""
        todo = S & (self.hi >= self.h)
        G = np.zeros_like(S)
        unsafe = ~S
        if not todo.any() or not unsafe.any():
            return G
        ys, xs = np.nonzero(todo)
        for zy, zx, ok, _, keep in self.rings(ys, xs, self.hi[ys, xs]):
            hit = np.zeros(zy.shape, bool)
            hit[ok] = unsafe[zy[ok], zx[ok]]
            found = hit.any(axis=1)
            G[ys[keep][found], xs[keep][found]] = True
            keep[keep.copy()] = ~found                # found cells leave the search
        return G

    def subgoal(self, G):
        idx = np.flatnonzero(G)
        if idx.size == 0:
            return None
        width = (self.hi - self.lo).ravel()
        if self.goal is None:
            w = width[idx]
            best, dist = int(idx[int(np.argmax(w))]), None
        else:
            dv = np.hypot(self.cx[idx] - self.goal[0], self.cy[idx] - self.goal[1])
            order = np.lexsort((idx, dv))[:max(0, min(self.n_frontier, idx.size))]
            if order.size == 0:
                return None
            cand = idx[order]
            j = int(np.argmax(width[cand]))
            best, dist = int(cand[j]), float(dv[order][j])
        return {"index": best, "ix": best % self.nx, "iy": best // self.nx,
                "x": float(self.cx[best]), "y": float(self.cy[best]),
                "width": float(width[best]), "dist_to_goal": dist}

    def begin_step(self):
        self.t += 1
        lo, hi, cl, cu = self.lo, self.hi, self.c_lo, self.c_hi
        n_empty = int((np.maximum(lo, cl) > np.minimum(hi, cu)).sum())
        nlo = np.maximum(lo, np.minimum(cl, hi))
        self.hi = np.minimum(hi, np.maximum(cu, nlo))
        self.lo = nlo
        S = self.safe_pass(self.S)
        while self.closure:
            S2 = self.safe_pass(S)
            if np.array_equal(S2, S):
                break
            S = S2
        self.S = S
        self.G = self.expanders(S)
        self.sub = self.subgoal(self.G)
        self.history.append({"t": self.t, "n_safe": int(S.sum()), "n_frontier": int(self.G.sum()),
                             "n_empty_intersections": n_empty,
                             "subgoal_index": None if self.sub is None else self.sub["index"]})

    def observe(self, batch):
        t0 = time.perf_counter()
        if len(batch):
            self.gp.add(batch[:, :2], batch[:, 2])
        mu, var = self.gp.posterior()
        self.gp_seconds += time.perf_counter() - t0
        self.mu = mu.reshape(self.S.shape)
        self.sigma = np.sqrt(np.maximum(var, 0.0)).reshape(self.S.shape)
        self.c_lo = self.mu - self.a * self.sigma
        self.c_hi = self.mu + self.a * self.sigma

    def result(self):
        g = self.expansion_counts(np.ones_like(self.S))
        fin = lambda a: [v if math.isfinite(v) else ("inf" if v > 0 else "-inf" if v < 0
                                                      else "nan") for v in a.ravel().tolist()]
        return {"nx": self.nx, "ny": self.ny, "n_cells": self.nx * self.ny,
                "n_measurements": self.t - 1, "t_final": self.t,
                "mu": fin(self.mu), "sigma": fin(self.sigma), "lower": fin(self.lo),
                "upper": fin(self.hi), "safe": self.S.astype(int).ravel().tolist(),
                "frontier": self.G.astype(int).ravel().tolist(), "g": g.ravel().tolist(),
                "safe_indices": np.flatnonzero(self.S).tolist(),
                "frontier_indices": np.flatnonzero(self.G).tolist(),
                "subgoal": self.sub, "history": self.history}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("case")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--gp", choices=("dense", "incremental"), required=True)
    ap.add_argument("--timing", action="store_true")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    with open(args.case) as f:
        case = json.load(f)
    r = Replay(case, args.gp)
    for batch in as_batches(case.get("measurements", [])):
        r.begin_step()
        r.observe(batch)
    r.begin_step()
    out = r.result()
    with open(args.output, "w") as f:
        json.dump(out, f)
    if args.timing:
        total = time.perf_counter() - t0
        print("numpy_replay --gp %s: %.3f s (GP %.3f s, the rest %.3f s)"
              % (args.gp, total, r.gp_seconds, total - r.gp_seconds), file=sys.stderr)


if __name__ == "__main__":
    main()
