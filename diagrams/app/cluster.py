"""`--dask ADDRESS` or `--dask local:N`: the sweeps that take `--workers N` run on a Dask cluster instead.

The calibration takes any concurrent.futures.Executor; a Dask client's `get_executor()` is one. Drake
objects do not pickle (DESIGN.md fact 18), so what travels to a worker is a ChunkJob of parameters and
arrays, and each worker builds its own simulation: every worker needs hapticsim installed, the same
version as here.
"""

import os
from contextlib import contextmanager, nullcontext

LOCAL = "local:"
MISSING = "--dask needs the optional dependency distributed: pip install 'hapticsim[cluster]'"


def parse_dask(spec: str) -> int | str:
    """The number of local worker processes of `local:N`, or the scheduler address of anything else."""
    if not isinstance(spec, str) or not spec.strip():
        raise ValueError(f"--dask takes a scheduler address (tcp://HOST:PORT) or local:N (got {spec!r})")
    spec = spec.strip()
    if not spec.startswith(LOCAL):
        return spec
    count = spec[len(LOCAL):]
    if not count.isdigit() or int(count) < 1:
        raise ValueError(f"--dask local:N needs a positive whole number of worker processes (got {spec!r})")
    return int(count)


@contextmanager
def dask_client(spec: str):
    """A Dask Client of the cluster `spec` names, closed (and a local cluster shut down) when the block ends.

    spec: `local:N`, a LocalCluster of N single-threaded worker processes on this machine, or the
    address of a running scheduler (`dask scheduler` prints it; start workers with `dask worker ADDRESS`).
    """
    target = parse_dask(spec)
    try:
        # distributed is an optional extra (hapticsim[cluster]): imported only when a cluster is asked for.
        from distributed import Client, LocalCluster
    except ImportError:
        raise ValueError(MISSING) from None
    cluster = None
    try:
        if isinstance(target, int):
            # One thread per process: a simulation holds the interpreter, threads would only queue.
            cluster = LocalCluster(n_workers=target, threads_per_worker=1, processes=True, dashboard_address=None)
            client = Client(cluster)
        else:
            client = Client(target, timeout="10s")
    except OSError as error:  # no scheduler there (distributed raises OSError subclasses, TimeoutError too)
        if cluster is not None:
            cluster.close()
        raise ValueError(f"--dask {spec}: cannot reach a Dask scheduler ({error})") from None
    try:
        yield client
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


@contextmanager
def dask_executor(spec: str):
    """A concurrent.futures.Executor on the Dask cluster `spec` names (dask_client), for the block."""
    with dask_client(spec) as client:
        # pure=False: two tasks are never taken for the same one and run once (no result caching by key).
        yield client.get_executor(pure=False)


@contextmanager
def dask_scheduler(spec: str):
    """The address of the scheduler of the cluster `spec` names (dask_client), for the block: for processes
    that open their own clients to it (the report's sections, each in a worker process of its own)."""
    with dask_client(spec) as client:
        yield client.scheduler_info()["address"]


def executor_at(spec: str | None):
    """dask_executor(spec) as a context manager, or one that gives None for no spec."""
    return nullcontext() if spec is None else dask_executor(spec)


def executor_for(args):
    """The --dask executor of a command's arguments as a context manager, or one that gives None."""
    return executor_at(getattr(args, "dask", None))


def check_workers(args, *, workers_beside_dask: bool = False) -> None:
    """Refuses a --workers below 1, a --dask that names no cluster, and both at once, before any work.

    workers_beside_dask: a command whose --workers counts other processes than its --dask work's (the report's
    sections, whose calibrations go to the cluster) takes both."""
    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers must be at least 1 (got {args.workers})")
    cores = os.cpu_count() or 1
    if args.workers is not None and args.workers > cores:
        raise ValueError(f"--workers {args.workers} is more than this machine's {cores} cores (a simulation "
                         "process keeps a core busy; more of them only take turns)")
    if getattr(args, "dask", None) is not None:
        if args.workers is not None and not workers_beside_dask:
            raise ValueError("--workers runs processes here and --dask on a Dask cluster: give one")
        parse_dask(args.dask)
