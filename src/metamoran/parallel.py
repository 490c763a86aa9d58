"""Dask distributed for work beyond one process: the evaluation's scenes
(:func:`metamoran.eval.runner.run_scenes`) and ``metamoran run``'s batches
(:func:`metamoran.runs.batch.run_captures`).

- :func:`dask_client`: a client on a given scheduler, or on a local cluster of
  single-threaded worker processes started under :data:`LOCAL_CLUSTER_CONFIG`.
- :func:`finished_in_turn`: submit calls to it, at most so many at a time, and yield
  each as it finishes.
- :func:`task_failure`: the one-line error of a task that failed outside its own error
  handling (its worker's death).
- :func:`single_threaded_blas`: BLAS pools held to one thread, so that a result does not
  depend on where it ran.
"""

from __future__ import annotations

import itertools
import logging
import os
import signal
import threading
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager

__all__ = ["WORKER_THREAD_ENV", "LOCAL_CLUSTER_CONFIG", "single_threaded_blas",
           "dask_client", "finished_in_turn", "task_failure"]


WORKER_THREAD_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
                     "MKL_NUM_THREADS": "1"}
"""Environment of the local cluster's worker processes: one BLAS/OpenMP thread each, so
N single-threaded workers use N cores without oversubscribing them (scenes are the
parallel unit)."""

LOCAL_CLUSTER_CONFIG = {
    "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
    "distributed.nanny.pre-spawn-environ.DASK_LOGGING__DISTRIBUTED": "critical",
    "distributed.scheduler.allowed-failures": 0,
}
"""Dask settings under which the local cluster is started (:func:`dask_client`).

- Its nannies do not set ``MALLOC_TRIM_THRESHOLD_`` (Dask's default, 65536, meant to
  hand freed memory back to the OS). Setting any of glibc's malloc thresholds turns off
  glibc's dynamic mmap threshold, so every large temporary array of a scene becomes a
  fresh ``mmap`` whose pages are faulted in again: on 4 suite scenes in one process,
  30.7 s wall (10.3 s in the kernel, 2.5 M minor page faults) against 19.0 s (0.9 s,
  36 k) with glibc's defaults (notes/eval.md, Session 3). The variable is left as the
  user's environment has it.
- Every worker process, a restarted one included, starts with Dask's logs at CRITICAL
  (``DASK_LOGGING__DISTRIBUTED``, read when ``distributed`` is imported). The
  cluster's ``silence_logs`` quiets only the nanny's own logger in a worker process, so
  a worker restarted after a death printed its start-up and shut-down logs, with a
  traceback, among the batch's lines (measured, notes/io.md, session 18).
- A task whose worker dies is not retried (``allowed-failures`` 0; Dask's default, 3,
  runs it on up to 4 workers): it fails at once with ``KilledWorker``, which
  :func:`task_failure` words, and only it (the tasks are given to the workers one at a
  time each, :func:`finished_in_turn`). A scene or capture is deterministic: one that
  kills its worker (its own memory, most often) kills the next one too, each retry
  costs the batch its time and memory again, and a retry placed on a busy worker
  killed that one as well, losing the finished result it still held, which was then
  computed again (measured in session 18 with one retry: a finished scene ran twice
  in 5 of 5 runs). A worker killed by chance, for another process's memory, thus
  fails its task too (session 18: one capture of a batch of 3 whose worker was killed
  with SIGKILL; Dask's retries had finished it); ``metamoran run --resume`` and the
  next ``metamoran eval`` run it again, and nothing else."""


def single_threaded_blas():
    """A context limiting BLAS/OpenMP pools to one thread inside it.

    For workers started elsewhere (``--scheduler``) without :data:`WORKER_THREAD_ENV`,
    and for ``metamoran run`` in its own process: a BLAS reduction's summation order
    depends on its thread count, so a capture gives the same bytes whether it runs
    alone, in a serial batch, on a Dask worker or in the evaluation (measured: one
    depth-image coordinate 5.5602 against 5.5603 m otherwise). The price on the 2-core
    machine is small: ``run_pipeline`` on a depth-los capture took a median 12.37 s wall
    (12.22 s CPU) with one thread against 11.97 s (23.43 s CPU) with two, 3 runs each
    (notes/io.md, session 17).
    """
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # scikit-learn's dependency; without it rely on the environment
        from contextlib import nullcontext

        return nullcontext()
    return threadpool_limits(limits=1)


@contextmanager
def dask_client(*, workers: int | None = None, scheduler: str | None = None):
    """A Dask ``Client``: on ``scheduler``, or on a local cluster of ``workers``
    single-threaded processes (:data:`WORKER_THREAD_ENV`, default the CPU count),
    closed (with the cluster) on exit.

    The local cluster has no dashboard (its web server costs start-up time and nobody
    watches it) and is started under :data:`LOCAL_CLUSTER_CONFIG`. Its scheduler still
    serves health checks over HTTP, on port 8787 or, when another cluster holds that,
    on a free one; Dask's warning about the latter is not passed on (two batches at
    once are normal here). Dask's own logs are silenced below CRITICAL, in the workers
    too (:data:`LOCAL_CLUSTER_CONFIG`): every failure reaches the user through the
    scene records or the batch's outcomes, a worker's death included (``KilledWorker``
    from its future, :func:`task_failure`), while what Dask logs is the noise of
    closing a cluster (tasks cancelled by Ctrl-C, a worker's heartbeat to a scheduler
    already closed, with its traceback). Ctrl-C reaches the parent only
    (:func:`_workers_deaf_to_ctrl_c`).
    """
    import warnings

    import dask
    from dask.distributed import Client, LocalCluster

    if scheduler:
        client, cluster = _remote_client(scheduler), None
    else:
        with (dask.config.set(LOCAL_CLUSTER_CONFIG), warnings.catch_warnings(),
              _workers_deaf_to_ctrl_c()):
            warnings.filterwarnings("ignore", message=r"Port \d+ is already in use",
                                    category=UserWarning)
            cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1,
                                   threads_per_worker=1, processes=True,
                                   dashboard_address=None, env=WORKER_THREAD_ENV,
                                   silence_logs=logging.CRITICAL)
        client = Client(cluster)
    try:
        yield client
    except BaseException:
        _close(client, cluster, settle=False)
        raise
    _close(client, cluster, settle=True)


def _remote_client(address: str):
    """A client of the Dask scheduler at ``address``; :class:`~metamoran.errors.InputError`
    naming the address when there is none to be reached there.

    Dask refuses a malformed address with ``ValueError`` (``foo``: no port), an unknown
    scheme with a bare ``AssertionError`` (``http://host``), and a scheduler that does not
    answer with ``OSError`` after its connect timeout (``distributed.comm.timeouts.connect``,
    30 s by default); each reached the CLI as a traceback or a line that named nothing.
    """
    from dask.distributed import Client

    from .errors import InputError

    try:
        return Client(address)
    except (OSError, ValueError, AssertionError) as exc:
        reason = str(exc) or "not an address Dask can connect to"
        raise InputError(None, "scheduler address", expected="a running Dask scheduler at "
                         "tcp://host:port", found=f"{address}: {reason}") from None


_SETTLE_TIMEOUT_S = 10.0
"""Longest wait for restarted workers before a local cluster is closed (s). A worker
process starts in ~0.5-1 s on this project's 2-core machines (session 18)."""


def _close(client, cluster, *, settle: bool) -> None:
    """Close ``client`` and the local ``cluster`` (None: a remote one, left running).

    A nanny whose worker died starts a new worker process; closing the cluster while it
    does failed inside Dask (``AssertionError: can only join a started process``, with
    a traceback: in 3 of 5 runs in which a task killed its worker and was retried,
    Dask's default, measured in session 18). So when ``settle``, the workers are first
    given up to :data:`_SETTLE_TIMEOUT_S` to be all back; on an exception in flight
    (Ctrl-C included) the close does not wait. Should Dask's error come all the same, it
    is not let end the run or hide the exception in flight: the work is done, and the
    worker processes are daemons, which end with this process at the latest.
    """
    if settle and cluster is not None:
        try:
            client.wait_for_workers(len(cluster.workers), timeout=_SETTLE_TIMEOUT_S)
        except TimeoutError:
            pass  # close anyway: a nanny that cannot restart its worker is closed too
    client.close()
    if cluster is not None:
        try:
            cluster.close()
        except AssertionError:  # Dask's race with a restarting worker, above
            pass


@contextmanager
def _workers_deaf_to_ctrl_c():
    """SIGINT ignored while the local workers are spawned, so that they inherit it.

    Ctrl-C signals the terminal's whole process group: each worker process would raise
    KeyboardInterrupt in its event loop and print a traceback while the parent stops. A
    process started with SIGINT ignored keeps it ignored (Python and asyncio then
    install no handler), so only the parent sees Ctrl-C, and it closes the cluster,
    which ends the workers. Outside the main thread signals cannot be changed, and
    nothing is done.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def finished_in_turn(client, function: Callable, calls: Iterable[tuple[object, tuple]],
                     *, in_flight: int | None = None
                     ) -> Iterator[tuple[object, object, Exception | None]]:
    """Run ``function(*args)`` on ``client`` for each ``(tag, args)`` of ``calls``;
    yield ``(tag, value, error)`` as each finishes.

    Parameters
    ----------
    client : distributed.Client
    function : callable
        Importable or picklable by the workers; each call is one task (``pure=False``).
    calls : iterable of (tag, tuple)
        The calls' tags (anything, handed back) and positional arguments.
    in_flight : int, optional
        At most this many tasks submitted at a time (a new one as each finishes); None
        submits them all at once and leaves the placing to the scheduler.

    Returns
    -------
    iterator of (tag, value, error)
        In the order they finish: the call's return value and None, or None and the
        exception the task ended with (``KilledWorker`` when its worker died,
        :func:`task_failure`).

    Notes
    -----
    With ``in_flight`` the number of the cluster's one-thread workers, each worker
    holds only the task it runs. Dask places tasks that it does not see as a large
    uniform group (fewer than twice the cluster's threads) on workers at once, several
    to a worker, and counts every task a dead worker held as having killed it: an
    innocent scene then failed with the guilty one (measured in session 18, 4 scenes on
    2 workers, without retries). A finished task's future is released as soon as its
    value is fetched: a value still held on a worker that dies is computed again (a
    finished scene ran twice in the same test). Each new task waits for one scheduler
    round trip, milliseconds against a scene's seconds.
    """
    from dask.distributed import as_completed

    if in_flight is not None and in_flight < 1:
        raise ValueError(f"in_flight must be at least 1, got {in_flight}")
    waiting = iter(calls)
    tags: dict[str, object] = {}
    finished = as_completed()

    def submit(count: int | None) -> None:  # the next ``count`` calls (None: all)
        for tag, args in itertools.islice(waiting, count):
            future = client.submit(function, *args, pure=False)
            tags[future.key] = tag
            finished.add(future)

    submit(in_flight)
    for future in finished:
        tag = tags.pop(future.key)
        try:
            value, error = future.result(), None
        except Exception as exc:  # noqa: BLE001 - handed to the caller
            value, error = None, exc
        future.release()
        del future
        if in_flight is not None:
            submit(1)
        yield tag, value, error


def task_failure(exc: BaseException) -> str:
    """The one-line error of a scene or capture whose Dask task failed outside its own
    error handling: its worker's death worded for the user, anything else as its type
    and message.

    ``KilledWorker``'s own text names a task id and worker address and sends the reader
    to the worker logs, which :data:`LOCAL_CLUSTER_CONFIG` silences.
    """
    from distributed.scheduler import KilledWorker

    if isinstance(exc, KilledWorker):
        return ("its worker process died while running it (ended from outside, most "
                "often by the system's out-of-memory killer)")
    return f"{type(exc).__name__}: {exc}"
