"""Where the chunks of a sweep run: in this process, in local worker processes or on a Dask
cluster. Each executor calls ``evaluate(spec, index, inputs)`` for the chunks ``todo`` and yields
(index, columns) as they finish, in any order; the chunks, not the executor, fix the results.

``evaluate`` is sent to the workers by reference (pickled by its module path), so it must be a
module-level function, such as :func:`scenarios.studies.sweep.cases.evaluate_chunk`.
"""

from __future__ import annotations

import os

from scenarios.errors import ScenarioError

__all__ = ["serial", "processes", "dask", "worker_threads", "DASK_MISSING"]

DASK_MISSING = ("a Dask scheduler needs Dask, which is not installed: pip install "
                "'magic-formula-vd[dask]' (or run without --scheduler: local processes)")


def serial(evaluate, spec, todo, chunk_inputs):
    """One chunk after the other, in this process."""
    for index in todo:
        yield index, evaluate(spec, index, chunk_inputs[index])


def worker_threads(workers: int) -> int:
    """Cores for the compiled path (OpenMP) in each of ``workers`` local processes: the CPUs
    shared out (1 each when there are as many workers as CPUs), so that they do not
    oversubscribe the machine; ``$VEHICLE_COMPILED_THREADS`` of the caller wins when set."""
    from vehicle.compiled import THREADS_ENV, default_threads
    if os.environ.get(THREADS_ENV):
        return default_threads()
    return max(default_threads() // max(int(workers), 1), 1)


def _init_worker(threads: int):
    from vehicle.compiled import THREADS_ENV
    os.environ[THREADS_ENV] = str(threads)


def processes(evaluate, spec, todo, chunk_inputs, workers: int):
    """A local pool of ``workers`` processes; a dead worker is a one-line ScenarioError (the
    finished chunks are saved by the caller as they arrive). Each worker's compiled path uses
    :func:`worker_threads` cores; the first compiles, the others load the library from the
    disk cache."""
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool
    with ProcessPoolExecutor(max_workers=workers, initializer=_init_worker,
                             initargs=(worker_threads(workers),)) as pool:
        futures = {pool.submit(evaluate, spec, index, chunk_inputs[index]): index
                   for index in todo}
        try:
            for future in as_completed(futures):
                yield futures[future], future.result()
        except BrokenProcessPool:
            raise ScenarioError("a worker process died (out of memory or killed); the finished "
                                "chunks are saved: run the sweep again to resume") from None
        finally:
            for future in futures:
                future.cancel()


def dask(evaluate, spec, todo, chunk_inputs, scheduler):
    """A Dask cluster: ``scheduler`` is its address ("tcp://host:8786") or a
    dask.distributed.Client (left open). The spec is scattered once to every worker."""
    try:
        from dask.distributed import Client, as_completed
    except ImportError:  # the optional extra [dask]
        raise ScenarioError(DASK_MISSING) from None
    own = not isinstance(scheduler, Client)
    if own:
        try:
            client = Client(scheduler, timeout=30)
        except (OSError, TimeoutError) as error:
            raise ScenarioError(f"cannot reach the Dask scheduler at {scheduler!r} "
                                f"({error})") from None
    else:
        client = scheduler
    try:
        digest = spec.digest()[:12]
        spec_future = client.scatter(spec, broadcast=True)
        futures = {client.submit(evaluate, spec_future, index, chunk_inputs[index],
                                 key=f"sweep-{digest}-chunk-{index}", pure=False,
                                 retries=1): index for index in todo}
        for future in as_completed(list(futures)):
            yield futures[future], future.result()
    finally:
        if own:
            client.close()
