#!/usr/bin/env python3
"""Generate the 100x100 / 500-measurement replay case of the speed benchmark, and its expected
output from the shared reference oracle.

Development tool (not run by ctest): the case and the oracle's output are committed under
tests/data/bench/ and checked by tests/unit/cli/replay_test.cpp (Replay.BenchCaseMatchesTheOracle);
tests/bench/numpy_replay.py and bench_core's ReplayBenchCase time it.

    /usr/bin/python3 tests/oracle/make_bench_case.py ORACLE_DIR OUT_DIR

The measurements follow a random walk from the start (0.7 cells per step, no subgoal in the loop),
so the case needs no oracle run to generate; the oracle then replays it once (19 minutes on a 2-core machine:
it is brute force).
"""
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import make_cases  # noqa: E402


class _NoOracle:
    """Stands in for the oracle while the walk is generated (the walk ignores subgoals)."""

    class SaegtOracle:
        def __init__(self, case):
            pass

        def begin_step(self):
            return None

        def observe(self, batch):
            pass


def main():
    oracle_dir, out_dir = sys.argv[1], sys.argv[2]
    sys.path.insert(0, oracle_dir)
    import saegt_oracle as oracle
    os.makedirs(out_dir, exist_ok=True)
    rng = np.random.default_rng(20261223)
    name = "r01_walk_100x100_500"
    case = make_cases.make_case(_NoOracle, rng, name, nx=100, ny=100, res=0.25, origin=(0, 0),
                                goal_mode="goal", driver="walk", steps=500, ell_cells=3.0)
    case["meta"]["generator"] = "tests/oracle/make_bench_case.py"
    with open(os.path.join(out_dir, name + ".json"), "w") as fcase:
        json.dump(case, fcase)
    out = oracle.run(case)
    oracle.dump(out, os.path.join(out_dir, name + ".expected.json"))
    last = out["history"][-1]
    print("%s |S|=%d |G|=%d sub=%s" % (name, last["n_safe"], last["n_frontier"],
                                       last["subgoal_index"]))


if __name__ == "__main__":
    main()
