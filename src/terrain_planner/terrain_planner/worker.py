"""Planning requests on one worker thread: the node's arbitration without ROS.

A front end (the node's topics, its action servers, a test) hands the worker
:class:`Job` objects.  The worker runs one at a time and holds at most one
pending job per ``slot`` (each action, and the topics, as planner_server has
one pending goal per action server); pending jobs run oldest first, nothing
else is ever queued:

* a new job replaces the pending one of its slot, which is finished at once
  with :class:`.errors.PlanningCanceled` ("superseded");
* under the ``queue`` policy (Nav2's planner_server) the running job
  finishes; under ``latest`` a new job also cancels the running one of no
  higher priority, which stops at its next budget check;
* :meth:`PlanningWorker.cancel` cancels one job by its number, pending or
  running; :meth:`PlanningWorker.cancel_all` every one (a deactivation);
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
from .errors import InvalidInput, PlanningCanceled

#: How a new job treats the running one: ``queue`` lets it finish (Nav2's planner_server), ``latest``
#: cancels it.
POLICIES = ("queue", "latest")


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
    priority : int
        Under the ``latest`` policy a job never cancels a running one of
        higher priority (action goals outrank topic goals).
    slot : str
        Jobs of one slot replace each other while they wait; '' = the label.
    """

    seq: int
    run: Callable
    finish: Callable
    label: str = ""
    priority: int = 0
    slot: str = ""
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
    """Runs :class:`Job` objects one at a time (module docstring).

    Parameters
    ----------
    name : str
        The thread's name.
    on_error : callable, optional
        ``on_error(job, text)`` when ``finish`` itself raises (``text`` is the
        traceback); the worker stays alive either way.
    policy : str
        One of :data:`POLICIES`; :attr:`policy` changes it later.
    """

    def __init__(self, name: str = "terrain_planner_worker", on_error: Callable | None = None,
                 policy: str = "queue") -> None:
        self._cv = threading.Condition()
        self._policy = _checked_policy(policy)
        self._pending: dict[str, Job] = {}   # slot -> the job waiting in it
        self._running: Job | None = None
        self._closing = False   # the running job's run has returned: it is being finished
        self._stopping = False
        self._on_error = on_error
        self._world_key = None
        self._world = None
        self._thread = threading.Thread(target=self._loop, name=name, daemon=True)
        self._thread.start()

    # ----------------------------------------------------------------- front end

    @property
    def policy(self) -> str:
        """``queue`` or ``latest`` (:data:`POLICIES`)."""
        with self._cv:
            return self._policy

    @policy.setter
    def policy(self, value: str) -> None:
        value = _checked_policy(value)
        with self._cv:
            self._policy = value

    def submit(self, job: Job) -> None:
        """Hand over a job: it replaces the pending job of its slot (finished as superseded), and under
        the ``latest`` policy cancels the running one of no higher priority.  After :meth:`stop` the
        job is finished as cancelled at once."""
        refused = superseded = None
        slot = _slot(job)
        with self._cv:
            running = self._running
            if self._stopping:
                refused = PlanningCanceled("the planner is shutting down")
            else:
                superseded = self._pending.pop(slot, None)
                self._pending[slot] = job
                if self._policy == "latest" and running is not None and running.priority <= job.priority \
                        and not self._closing:
                    running.cancel.cancel(f"request #{running.seq} was superseded by newer request #{job.seq} "
                                          f"({_label(job)})")
                self._cv.notify()
        if refused is not None:
            self._finish(job, None, refused)
        if superseded is not None:
            self._finish(superseded, None, PlanningCanceled(
                f"request #{superseded.seq} was superseded by newer request #{job.seq} ({_label(job)}) "
                "before planning started"))

    def cancel(self, seq: int, reason: str = "") -> bool:
        """Cancel the job numbered ``seq``: a pending one is finished as cancelled now, a running one
        stops at its next budget check (and is finished by the worker).  False when no such job is
        pending or running, or its run has returned (its answer is decided)."""
        with self._cv:
            waiting = next((slot for slot, j in self._pending.items() if j.seq == seq), None)
            if waiting is not None:
                job = self._pending.pop(waiting)
            elif self._running is not None and self._running.seq == seq and not self._closing:
                self._running.cancel.cancel(reason or f"request #{seq} was canceled")
                return True
            else:
                return False
        self._finish(job, None, PlanningCanceled(reason or f"request #{seq} was canceled before planning started"))
        return True

    def cancel_all(self, reason: str) -> None:
        """Cancel the pending and the running job (the running one stops at its next budget check)."""
        with self._cv:
            pending, self._pending = list(self._pending.values()), {}
            if self._running is not None and not self._closing:
                self._running.cancel.cancel(reason)
        for job in pending:
            self._finish(job, None, PlanningCanceled(reason))

    @property
    def idle(self) -> bool:
        """True when no job is pending or running."""
        with self._cv:
            return not self._pending and self._running is None

    @property
    def running(self) -> Job | None:
        """The job being planned, if any."""
        with self._cv:
            return self._running

    @property
    def pending(self) -> Job | None:
        """The oldest job waiting for the running one to finish, if any."""
        with self._cv:
            return min(self._pending.values(), key=lambda j: j.seq, default=None)

    @property
    def pending_jobs(self) -> list:
        """Every waiting job, oldest first."""
        with self._cv:
            return sorted(self._pending.values(), key=lambda j: j.seq)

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
            pending, self._pending = list(self._pending.values()), {}
            if self._running is not None:
                self._running.cancel.cancel("the planner is shutting down")
            self._cv.notify_all()
        for job in pending:
            self._finish(job, None, PlanningCanceled("the planner is shutting down"))
        if self._thread.is_alive() and self._thread is not threading.current_thread():
            self._thread.join(timeout)

    # ----------------------------------------------------------------- worker thread

    def forget_world(self) -> None:
        """Drop the cached world (any thread): the next :meth:`world` builds it again."""
        with self._cv:
            self._world_key = _FORGOTTEN

    def world(self, key, build: Callable):
        """The world for ``key``, built by ``build()`` only when the key changed or it was forgotten
        (worker thread only: call it from a job's ``run``)."""
        with self._cv:
            stale = key != self._world_key or self._world is None
        if stale:
            world = build()
            with self._cv:
                self._world, self._world_key = world, key
        return self._world

    def _loop(self) -> None:
        while True:
            with self._cv:
                while not self._pending and not self._stopping:
                    self._cv.wait()
                if self._stopping:
                    return
                oldest = min(self._pending, key=lambda slot: self._pending[slot].seq)
                job = self._pending.pop(oldest)
                self._running = job
            result, error = None, None
            try:
                result = job.run(self, job.cancel)
            except Exception as exc:  # a job's failure is its answer; the thread stays alive
                error = exc
            with self._cv:
                # From here the job's answer is decided: a cancel now would be reported as accepted
                # and then ignored, so cancel() says the job is no longer cancellable.
                self._closing = True
            if error is None and job.cancel.is_set():
                # Cancelled after the plan's last budget check: the caller asked for no result.
                result, error = None, PlanningCanceled(cancel_reason(job.cancel, f"request #{job.seq} was canceled"))
            # Finished before it stops counting as running: whoever waits for the worker to be idle
            # then knows the job's answer is out.
            self._finish(job, result, error)
            with self._cv:
                self._running, self._closing = None, False

    def _finish(self, job: Job, result, error) -> None:
        try:
            job._finish(result, error)
        except Exception:
            if self._on_error is not None:
                try:
                    self._on_error(job, traceback.format_exc())
                except Exception:  # noqa: BLE001 - reporting must not kill the worker
                    pass


#: A world key no inputs have (:meth:`PlanningWorker.forget_world`).
_FORGOTTEN = object()


def _slot(job: Job) -> str:
    return job.slot or job.label


def _label(job: Job) -> str:
    return job.label or "unlabelled"


def _checked_policy(policy: str) -> str:
    if policy not in POLICIES:
        raise InvalidInput(f"the request policy must be one of {', '.join(POLICIES)}, got {policy!r}")
    return policy
