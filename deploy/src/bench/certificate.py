"""The Robotarium simulator's barrier certificate, timed (run by `baton bench
--robotarium` in a venv it makes, with robotarium-python-simulator from PyPI).

For each N: N robots on a jittered grid 0.4 m apart (every pair at least
Ds = 0.17 m apart, as Baton's swarm-N), nominal velocities at random up to
0.2 m/s, and `create_single_integrator_barrier_certificate()` called on them
repeatedly (fresh nominal velocities each call); prints one JSON line with
the median, minimum and count of calls per N.
"""

import json
import sys
import time

import numpy as np
from rps.utilities.barrier_certificates import (
    create_single_integrator_barrier_certificate,
)


def positions(n, rng):
    side = int(np.ceil(np.sqrt(n)))
    k = np.arange(n)
    grid = np.stack([(k % side) * 0.4, (k // side) * 0.4]).astype(float)
    return grid + rng.uniform(-0.05, 0.05, size=grid.shape)


def main():
    sizes = [int(a) for a in sys.argv[1].split(",")]
    budget = float(sys.argv[2]) if len(sys.argv) > 2 else 5.0
    rng = np.random.default_rng(0)
    certificate = create_single_integrator_barrier_certificate()
    out = []
    for n in sizes:
        x = positions(n, rng)
        times = []
        began = time.perf_counter()
        while len(times) < 3 or (time.perf_counter() - began < budget and len(times) < 200):
            dxi = rng.uniform(-0.2, 0.2, size=(2, n))
            t0 = time.perf_counter()
            u = certificate(dxi, x)
            times.append(time.perf_counter() - t0)
            if not np.all(np.isfinite(u)):
                raise SystemExit(f"N = {n}: the certificate returned a non-finite velocity")
        times.sort()
        out.append(
            {
                "n": n,
                "median_ms": 1e3 * times[len(times) // 2],
                "min_ms": 1e3 * times[0],
                "calls": len(times),
            }
        )
    print(json.dumps(out))


if __name__ == "__main__":
    main()
