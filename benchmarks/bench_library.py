"""Wall time of a whole gait library (grid and transitions) built serially and on a local Ray, in one run.

    python benchmarks/bench_library.py [--robot spejbl] [--workers 2]

Both builds solve the same tasks from the same start (the free optimum from the default guess); the
ratio serial / Ray is the parallel speed-up on this machine's cores. Also checks that the two libraries
are the same, bit for bit.
"""
from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from reference.optimal.library import SerialRunner, build_library  # noqa: E402
from reference.optimal.parallel import RayRunner  # noqa: E402
from reference.robots import ROBOT_NAMES  # noqa: E402


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", default="spejbl", choices=ROBOT_NAMES)
    parser.add_argument("--workers", type=int, default=2, help="CPUs of the local Ray")
    args = parser.parse_args(argv)
    runner = RayRunner(num_cpus=args.workers, verbose=False)
    times, libraries = {}, {}
    for name, r in (("ray", runner), ("serial", SerialRunner())):
        t0 = time.perf_counter()
        libraries[name] = build_library(args.robot, runner=r, verbose=False)
        times[name] = time.perf_counter() - t0
        lib = libraries[name]
        print(f"{name:<7} {times[name]:7.1f} s  {lib!r}", flush=True)
    same = all(np.array_equal(a.parameters, b.parameters) for a, b in
               zip(libraries["ray"].gaits, libraries["serial"].gaits))
    print(f"speed-up serial / Ray ({runner.cpus} CPUs): {times['serial'] / times['ray']:.2f}; "
          f"the same gaits bit for bit: {same}")
    runner.shutdown()


if __name__ == "__main__":
    main()
