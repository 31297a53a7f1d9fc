"""The per-call overhead of the Python module: 100 small maps converted in a Python loop.

    PYTHONPATH=build/python python3 examples/python/call_overhead.py [--repeats 5]

Each map is a 64×32 latlong, converted to a 32×32 sphere map (bilinear). The library's own time
for a call is what convert(..., with_stats=True) reports in "seconds" (measured in C++ around
the work: projections and resampling); the overhead is the wall time of a call from Python
(argument checks, the copy of the array into the library, the NaN scan, the output array)
minus that. Prints the medians over the 100 calls, best of --repeats loops.
"""
import argparse
import statistics
import time

import numpy as np

import sphmap


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--threads", type=int, default=1, help="library threads per call (1: the work stays on one core)")
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    maps = [rng.random((32, 64, 3), dtype=np.float32) for _ in range(100)]
    best = None
    for _ in range(args.repeats):
        wall, lib = [], []
        for m in maps:
            t0 = time.perf_counter()
            sphmap.convert(m, "latlong", "sphere", size=32, filter="bilinear", threads=args.threads)
            wall.append(time.perf_counter() - t0)
        for m in maps:
            _, stats = sphmap.convert(m, "latlong", "sphere", size=32, filter="bilinear", threads=args.threads,
                                      with_stats=True)
            lib.append(stats["seconds"])
        row = (statistics.median(wall), statistics.median(lib))
        if best is None or row[0] - row[1] < best[0] - best[1]:
            best = row
    wall, lib = best
    print(f"100 calls, 64×32 latlong → 32² sphere, bilinear, threads={args.threads}, best of {args.repeats}:")
    print(f"  per call from Python  {wall * 1e6:8.1f} µs (median)")
    print(f"  the library's work    {lib * 1e6:8.1f} µs (median, with_stats['seconds'])")
    print(f"  overhead              {(wall - lib) * 1e6:8.1f} µs per call")


if __name__ == "__main__":
    main()
