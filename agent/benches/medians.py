#!/usr/bin/env python3
"""Print the medians of the last `cargo bench -p baton-agent --bench qp` run,
per problem, with the Clarabel/exact ratio measured in that same run.

Usage: python3 agent/benches/medians.py [CRITERION_DIR]
(default: $CARGO_TARGET_DIR/criterion, else target/criterion)."""
import json
import os
import sys

base = sys.argv[1] if len(sys.argv) > 1 else os.path.join(
    os.environ.get("CARGO_TARGET_DIR", "target"), "criterion")
PROBLEMS = 64  # problems per per_robot iteration, see qp.rs


def median_ns(path):
    with open(os.path.join(base, path, "new", "estimates.json")) as f:
        return json.load(f)["median"]["point_estimate"]


for m in [4, 8, 12, 16, 32]:
    ex = median_ns(f"per_robot/exact/{m}") / PROBLEMS
    cl = median_ns(f"per_robot/clarabel/{m}") / PROBLEMS
    print(f"per-robot QP, {m:2} rows: exact {ex / 1e3:7.3f} µs, "
          f"clarabel {cl / 1e3:7.1f} µs, clarabel/exact {cl / ex:5.0f}x")
for group in ["centralized", "centralized_robotarium"]:
    for n in [8, 50, 200]:
        try:
            print(f"{group}/{n}: {median_ns(f'{group}/{n}') / 1e6:.3f} ms")
        except FileNotFoundError:
            pass
