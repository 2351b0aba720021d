"""Planning requests, latest wins, on one worker thread: the node's arbitration without ROS.

A front end (the node's topics, its action servers, a test) hands the worker
:class:`Job` objects.  The worker holds at most one pending job and runs one at
a time:

* a new job replaces the pending one, which is finished at once with
  :class:`.errors.PlanningCanceled` ("superseded"), and sets the running
  job's cancel event, so the running plan stops at its next budget check;
  nothing is ever queued;
* :meth:`PlanningWorker.cancel` cancels one job by its number, pending or
  running;
* every job is finished exactly once, with its result or its error, from the
  worker thread (or, for a job that never ran, from the thread that
  superseded or cancelled it);
* the world of the current inputs is built once per change and kept
  (:meth:`PlanningWorker.world`), so replans from a new start reuse the
  planner's heuristics.

It knows nothing of ROS: a job's ``run`` does the planning and ``finish``
reports it, so the node publishes topics or answers action goals in its own
callbacks, and the tests drive the worker with plain functions.
"""

from __future__ import annotations

import threading
import traceback
from dataclasses import dataclass, field
from typing import Callable

from .cancel import CancelToken, cancel_reason
from .errors import PlanningCanceled


@dataclass(eq=False)
class Job:
    """One request for the worker.

    Parameters
    ----------
    seq : int
        The request's number (for cancelling it and for the log); unique per
        worker, increasing.
    run : callable
        ``run(worker, cancel) -> result``, called on the worker thread with
        the job's ``threading.Event``; plans and returns what ``finish`` gets.
        It should pass ``cancel`` to the planner.
    finish : callable
        ``finish(result, error)``: exactly one of the two is None.  Called
        exactly once.
    label : str
        What made the request (``goal_pose``, ``compute_path_to_pose``...).
    """

    seq: int
    run: Callable
    finish: Callable
    label: str = ""
    cancel: CancelToken = field(default_factory=CancelToken, repr=False)
    _finished: bool = field(default=False, repr=False)
    _lock: threading.Lock = field(default_factory=threading.Lock, repr=False)

    def _finish(self, result, error) -> bool:
        """Call ``finish`` unless it has been called; True when this call did."""
        with self._lock:
            if self._finished:
                return False
            self._finished = True
        self.finish(result, error)
        return True

    @property
    def finished(self) -> bool:
        """Whether ``finish`` has been called."""
        return self._finished


class PlanningWorker:
    """Runs :class:`Job` objects one at a time, latest wins (module docstring).

    Parameters
    ----------
    name : str
        The thread's name.
    on_error : callable, optional
        ``on_error(job, text)`` when ``finish`` itself raises (``text`` is the
        traceback); the worker stays alive either way.
    """

    def __init__(self, name: str = "terrain_planner_worker", on_error: Callable | None = None) -> None:
        self._cv = threading.Condition()
        self._pending: Job | None = None
        self._running: Job | None = None
        self._stopping = False
        self._on_error = on_error
        self._world_key = None
        self._world = None
        self._thread = threading.Thread(target=self._loop, name=name, daemon=True)
        self._thread.start()

    # ----------------------------------------------------------------- front end

    def submit(self, job: Job) -> None:
        """Hand over a job: it replaces any pending one (finished as superseded) and cancels the
        running one.  After :meth:`stop` the job is finished as cancelled at once."""
        with self._cv:
            if self._stopping:
                superseded, job_now = None, job
            else:
                superseded, self._pending, job_now = self._pending, job, None
                if self._running is not None:
                    self._running.cancel.cancel(f"request #{self._running.seq} was superseded by newer request "
                                                f"#{job.seq} ({job.label or 'unlabelled'})")
                self._cv.notify()
        if job_now is not None:
            self._finish(job_now, None, PlanningCanceled("the planner is shutting down"))
        if superseded is not None:
            self._finish(superseded, None, PlanningCanceled(
                f"request #{superseded.seq} was superseded by newer request #{job.seq} ({job.label or 'unlabelled'}) "
            "before planning started"))

    def cancel(self, seq: int, reason: str = "") -> bool:
        """Cancel the job numbered ``seq``: a pending one is finished as cancelled now, a running one
        stops at its next budget check (and is finished by the worker).  False when no such job is
        pending or running."""
        with self._cv:
            if self._pending is not None and self._pending.seq == seq:
                job, self._pending = self._pending, None
            elif self._running is not None and self._running.seq == seq:
                self._running.cancel.cancel(reason or f"request #{seq} was canceled")
                return True
            else:
                return False
        self._finish(job, None, PlanningCanceled(reason or f"request #{seq} was canceled before planning started"))
        return True

    @property
    def idle(self) -> bool:
        """True when no job is pending or running."""
        with self._cv:
            return self._pending is None and self._running is None

    @property
    def running(self) -> Job | None:
        """The job being planned, if any."""
        with self._cv:
            return self._running

    @property
    def pending(self) -> Job | None:
        """The job waiting for the running one to stop, if any."""
        with self._cv:
            return self._pending

    @property
    def running_cancel(self) -> threading.Event | None:
        """The running job's cancel event, if a job is running."""
        with self._cv:
            return None if self._running is None else self._running.cancel

    @property
    def thread(self) -> threading.Thread:
        """The worker thread (its CPU time is what planning costs)."""
        return self._thread

    def stop(self, timeout: float = 5.0) -> None:
        """Cancel everything (pending and running jobs are finished as cancelled) and end the thread."""
        with self._cv:
            self._stopping = True
            pending, self._pending = self._pending, None
            if self._running is not None:
                self._running.cancel.cancel("the planner is shutting down")
            self._cv.notify_all()
        if pending is not None:
            self._finish(pending, None, PlanningCanceled("the planner is shutting down"))
        if self._thread.is_alive() and self._thread is not threading.current_thread():
            self._thread.join(timeout)

    # ----------------------------------------------------------------- worker thread

    def world(self, key, build: Callable):
        """The world for ``key``, built by ``build()`` only when the key changed (worker thread only:
        call it from a job's ``run``)."""
        if key != self._world_key or self._world is None:
            self._world = build()
            self._world_key = key
        return self._world

    def _loop(self) -> None:
        while True:
            with self._cv:
                while self._pending is None and not self._stopping:
                    self._cv.wait()
                if self._stopping:
                    return
                job, self._pending = self._pending, None
                self._running = job
            result, error = None, None
            try:
                result = job.run(self, job.cancel)
            except Exception as exc:  # a job's failure is its answer; the thread stays alive
                error = exc
            if error is None and job.cancel.is_set():
                # Cancelled after the plan's last budget check: the caller asked for no result.
                result, error = None, PlanningCanceled(cancel_reason(job.cancel, f"request #{job.seq} was canceled"))
            # Finished before it stops counting as running: whoever waits for the worker to be idle
            # then knows the job's answer is out.
            self._finish(job, result, error)
            with self._cv:
                self._running = None

    def _finish(self, job: Job, result, error) -> None:
        try:
            job._finish(result, error)
        except Exception:
            if self._on_error is not None:
                try:
                    self._on_error(job, traceback.format_exc())
                except Exception:  # noqa: BLE001 - reporting must not kill the worker
                    pass
