"""Runners for independent solves: the gait library's continuation chains and transitions as Ray tasks.

``reference`` never needs Ray: it is imported here, when a :class:`RayRunner` is made. Both runners have
one method, ``map(fn, argument_lists)`` -> the results in order, so a serial run and a Ray run of the same
tasks give the same results (each task is deterministic: one thread, its own problem objects).
"""
from __future__ import annotations

import os
import time


class RayRunner:
    """Runs each task as a Ray task of one CPU and one thread.

    Args:
        address: None starts a local Ray on this machine (``num_cpus`` of its cores, default all);
            "auto" or "ray://host:port" joins an existing cluster.
        num_cpus: CPUs of the local Ray (ignored when joining a cluster).
        verbose: print a line as each task finishes.
    """

    def __init__(self, address: str | None = None, num_cpus: int | None = None, verbose: bool = True):
        try:
            import ray
        except ImportError as exc:  # ray is in the install command; a bare reference install may lack it
            raise ImportError("RayRunner needs the 'ray' package (pip install ray)") from exc
        if num_cpus is not None and (int(num_cpus) != num_cpus or num_cpus < 1):
            raise ValueError(f"num_cpus must be a positive integer, got {num_cpus!r}")
        self.ray, self.verbose = ray, verbose
        if not ray.is_initialized():
            kwargs = dict(address=address, include_dashboard=False, logging_level="ERROR",
                          runtime_env={"env_vars": {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
                                                    "MKL_NUM_THREADS": "1"}})
            if address is None:
                kwargs["num_cpus"] = num_cpus or os.cpu_count()
            ray.init(**kwargs)
        self.cpus = int(ray.cluster_resources().get("CPU", 1))

    def map(self, fn, argument_lists):
        ray = self.ray
        remote = ray.remote(num_cpus=1)(fn)
        refs = [remote.remote(*args) for args in argument_lists]
        index = {ref: i for i, ref in enumerate(refs)}
        pending, t0 = list(refs), time.perf_counter()
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            if self.verbose:
                print(f"  task {index[done[0]] + 1}/{len(refs)} done ({time.perf_counter() - t0:.1f} s, "
                      f"{len(pending)} running or queued on {self.cpus} CPUs)", flush=True)
        return ray.get(refs)

    def shutdown(self) -> None:
        self.ray.shutdown()
