"""PlanningWorker (terrain_planner.worker): both policies (queue: the running job finishes; latest: a newer job
cancels it), priorities, one finish per job, the world cache, stop (no ROS).

The jobs' ``run`` functions are plain functions that wait on events, or plan with the real core
``Planner``. Nothing here concludes from wall-clock time: "it was cancelled" is read from the error
a job finishes with and from the worker thread's own CPU time (``thread_cpu``), which a loaded
machine does not stretch. The wall-clock timeouts (``STUCK``) only stop a stuck test.
"""

import itertools
import random
import threading
import time

import pytest

from core_helpers import assert_valid, box, world_with
from terrain_planner.errors import PlanningCanceled
from terrain_planner.planner import Planner
from terrain_planner.result import PlanResult
from terrain_planner.settings import PlannerSettings
from terrain_planner.worker import Job, PlanningWorker

STUCK = 30.0                    # [s] wall-clock timeout for a stuck test only


def thread_cpu(thread):
    """CPU time [s] a live thread has used (its pthread CPU clock)."""
    return time.clock_gettime(time.pthread_getcpuclockid(thread.ident))


def wait_for(predicate, timeout=STUCK):
    """Poll ``predicate`` until it is true; False after ``timeout`` (a stuck test)."""
    end = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > end:
            return False
        time.sleep(0.002)
    return True


class Finish:
    """A ``finish`` callback that records every call, its thread, and signals the first."""

    def __init__(self):
        self.calls = []
        self.threads = []
        self.done = threading.Event()

    def __call__(self, result, error):
        self.calls.append((result, error))
        self.threads.append(threading.current_thread())
        self.done.set()

    def wait(self, timeout=STUCK):
        assert self.done.wait(timeout), "finish was never called"
        return self.calls[0]

    @property
    def result(self):
        return self.wait()[0]

    @property
    def error(self):
        return self.wait()[1]


_SEQ = itertools.count(1)


def make_job(run, label="", priority=0, slot=""):
    finish = Finish()
    return Job(next(_SEQ), run, finish, label, priority, slot), finish


def returns(value, ran=None):
    """A ``run`` that returns ``value`` (and records that it ran)."""
    def run(worker, cancel):
        if ran is not None:
            ran.append(threading.current_thread())
        return value
    return run


def until_cancelled(started=None, after_cancel=None, then="return"):
    """A ``run`` that waits on its cancel event in a loop; then returns, raises PlanningCanceled, or
    (``after_cancel``) first waits for that event too, so the job stays running after its cancel."""
    def run(worker, cancel):
        if started is not None:
            started.set()
        end = time.monotonic() + STUCK
        while not cancel.wait(0.01):
            if time.monotonic() > end:
                return "never cancelled"
        if after_cancel is not None:
            after_cancel.wait(STUCK)
        if then == "raise":
            raise PlanningCanceled("the run noticed its cancel event")
        return "ignored the cancel"
    return run


def blocks_until(release, started=None):
    """A ``run`` that ignores its cancel event and returns only once ``release`` is set."""
    def run(worker, cancel):
        if started is not None:
            started.set()
        release.wait(STUCK)
        return "released"
    return run


@pytest.fixture
def worker():
    """A worker under the ``latest`` policy (most tests here are about cancelling the running job)."""
    errors = []
    w = PlanningWorker(name="test_worker", on_error=lambda job, text: errors.append((job, text)), policy="latest")
    w.errors = errors
    yield w
    w.stop()


def test_result_reaches_finish_once_on_the_worker_thread(worker):
    job, finish = make_job(returns(42))
    worker.submit(job)
    assert finish.wait() == (42, None)
    assert wait_for(lambda: worker.idle)
    worker.stop()
    assert not worker.thread.is_alive()
    assert finish.calls == [(42, None)] and job.finished
    assert finish.threads == [worker.thread]
    assert worker.errors == []


def test_exception_in_run_reaches_finish_as_the_error(worker):
    boom = ValueError("boom")

    def run(w, cancel):
        raise boom

    job, finish = make_job(run)
    worker.submit(job)
    assert finish.wait() == (None, boom)
    # The worker is still alive and runs the next job.
    nxt, finish2 = make_job(returns("next"))
    worker.submit(nxt)
    assert finish2.wait() == ("next", None)
    assert wait_for(lambda: worker.idle)
    assert len(finish.calls) == 1 and worker.thread.is_alive()


@pytest.mark.parametrize("then", ["return", "raise"])
def test_second_submit_cancels_the_running_job_and_runs(worker, then):
    started = threading.Event()
    a, fa = make_job(until_cancelled(started, then=then))
    worker.submit(a)
    assert started.wait(STUCK)
    assert worker.running is a and worker.running_cancel is a.cancel and not a.cancel.is_set()
    b, fb = make_job(returns("B"))
    worker.submit(b)
    assert a.cancel.is_set()
    assert fb.wait() == ("B", None)
    # A run that returns after its cancel is still reported cancelled; one that raises keeps its error.
    # (That the cancelled one's result is then None: test_a_run_returning_after_its_cancel_gives_no_result.)
    error = fa.error
    assert isinstance(error, PlanningCanceled)
    if then == "raise":
        assert "noticed" in str(error)
    assert wait_for(lambda: worker.idle)
    assert len(fa.calls) == len(fb.calls) == 1


def test_a_run_returning_after_its_cancel_gives_no_result(worker):
    """Job contract: finish gets exactly one of result and error. A run that ignores its cancel and
    returns is finished as cancelled, so its result must not be passed along with the error."""
    started = threading.Event()
    a, fa = make_job(until_cancelled(started))
    worker.submit(a)
    assert started.wait(STUCK)
    assert worker.cancel(a.seq) is True
    result, error = fa.wait()
    assert isinstance(error, PlanningCanceled)
    assert result is None, f"finish got both a result ({result!r}) and an error ({error!r})"


def test_three_back_to_back_the_middle_is_superseded_without_running(worker):
    release, started = threading.Event(), threading.Event()
    a, fa = make_job(blocks_until(release, started))
    worker.submit(a)
    assert started.wait(STUCK)
    b_ran, c_ran = [], []
    b, fb = make_job(returns("B", b_ran))
    c, fc = make_job(returns("C", c_ran))
    worker.submit(b)
    assert worker.pending is b and worker.running is a and a.cancel.is_set()
    assert not fb.done.is_set()
    worker.submit(c)
    # B is finished at once, from the submitting thread, as superseded; C waits; A still runs.
    assert fb.done.is_set() and fb.threads == [threading.current_thread()]
    result, error = fb.calls[0]
    assert result is None and isinstance(error, PlanningCanceled) and "superseded" in str(error)
    assert worker.pending is c and worker.running is a and not fa.done.is_set()
    release.set()
    assert fc.wait() == ("C", None)
    assert isinstance(fa.error, PlanningCanceled)
    assert wait_for(lambda: worker.idle)
    assert b_ran == [] and c_ran == [worker.thread]
    assert [len(f.calls) for f in (fa, fb, fc)] == [1, 1, 1]


def test_cancel_a_pending_job(worker):
    release, started = threading.Event(), threading.Event()
    a, fa = make_job(blocks_until(release, started))
    worker.submit(a)
    assert started.wait(STUCK)
    b_ran = []
    b, fb = make_job(returns("B", b_ran))
    worker.submit(b)
    assert worker.cancel(b.seq, "the client gave up") is True
    # Finished now, from this thread, with the reason given; no longer pending.
    assert fb.done.is_set() and fb.threads == [threading.current_thread()]
    assert fb.result is None and isinstance(fb.error, PlanningCanceled) and "the client gave up" in str(fb.error)
    assert worker.pending is None and worker.running is a
    assert worker.cancel(b.seq) is False            # gone: cancelling it again does nothing
    release.set()
    assert isinstance(fa.error, PlanningCanceled)   # B's submit cancelled A
    assert wait_for(lambda: worker.idle)
    assert b_ran == [] and len(fb.calls) == 1 and len(fa.calls) == 1


def test_cancel_a_running_job(worker):
    started = threading.Event()
    a, fa = make_job(until_cancelled(started))
    worker.submit(a)
    assert started.wait(STUCK)
    assert worker.cancel(a.seq) is True
    assert a.cancel.is_set()
    assert isinstance(fa.error, PlanningCanceled)
    assert fa.threads == [worker.thread]            # a running job is finished by the worker
    assert wait_for(lambda: worker.idle)
    assert worker.cancel(a.seq) is False
    assert len(fa.calls) == 1


def test_cancel_of_an_unknown_seq_is_false(worker):
    assert worker.cancel(10 ** 9) is False          # idle worker
    started = threading.Event()
    a, fa = make_job(until_cancelled(started))
    worker.submit(a)
    assert started.wait(STUCK)
    assert worker.cancel(a.seq + 10 ** 9) is False
    assert not a.cancel.is_set() and not fa.done.is_set() and worker.running is a
    assert worker.cancel(a.seq) is True
    assert isinstance(fa.error, PlanningCanceled)


def test_world_cache_builds_once_per_key(worker):
    builds = []

    def build(key):
        def make():
            builds.append((key, threading.current_thread()))
            return object()
        return make

    def job_for(key):
        return make_job(lambda w, cancel: w.world(key, build(key)))

    worlds = []
    for key in ("a", "a", "b", "b", "a"):
        job, finish = job_for(key)
        worker.submit(job)
        result, error = finish.wait()
        assert error is None
        worlds.append(result)
        assert wait_for(lambda: worker.idle)
    assert [k for k, _ in builds] == ["a", "b", "a"]
    assert all(t is worker.thread for _, t in builds)       # built on the worker thread
    assert worlds[0] is worlds[1] and worlds[2] is worlds[3]
    assert worlds[1] is not worlds[2] and worlds[4] is not worlds[0]


def test_finish_raising_does_not_kill_the_worker(worker):
    def bad_finish(result, error):
        raise RuntimeError("finish blew up")

    job = Job(next(_SEQ), returns(1), bad_finish, "bad")
    worker.submit(job)
    assert wait_for(lambda: len(worker.errors) == 1)
    failed, text = worker.errors[0]
    assert failed is job and "finish blew up" in text and job.finished
    assert worker.thread.is_alive()
    nxt, fn = make_job(returns(2))
    worker.submit(nxt)
    assert fn.wait() == (2, None)
    assert len(worker.errors) == 1


def test_on_error_raising_does_not_kill_the_worker():
    def on_error(job, text):
        raise RuntimeError("reporting failed too")

    w = PlanningWorker(on_error=on_error)
    try:
        w.submit(Job(next(_SEQ), returns(1), lambda r, e: 1 / 0))
        nxt, fn = make_job(returns(2))
        w.submit(nxt)
        assert fn.wait() == (2, None)
        assert w.thread.is_alive()
    finally:
        w.stop()


def test_stop_cancels_pending_and_running_and_ends_the_thread():
    w = PlanningWorker()
    started, release = threading.Event(), threading.Event()
    a, fa = make_job(until_cancelled(started, after_cancel=release))
    w.submit(a)
    assert started.wait(STUCK)
    b_ran = []
    b, fb = make_job(returns("B", b_ran))
    w.submit(b)                                     # sets A's cancel; A keeps running until released
    assert w.pending is b and w.running is a
    w.stop(timeout=0.0)
    assert fb.done.is_set() and fb.result is None and isinstance(fb.error, PlanningCanceled)
    assert w.pending is None and a.cancel.is_set()
    release.set()
    w.thread.join(STUCK)
    assert not w.thread.is_alive()
    assert isinstance(fa.error, PlanningCanceled)
    assert b_ran == [] and len(fa.calls) == len(fb.calls) == 1

    # After stop: a submitted job is finished as cancelled at once, from the caller, never run.
    c_ran = []
    c, fc = make_job(returns("C", c_ran))
    w.submit(c)
    assert fc.done.is_set() and fc.threads == [threading.current_thread()]
    assert fc.result is None and isinstance(fc.error, PlanningCanceled)
    assert c_ran == [] and w.pending is None


def test_stop_joins_a_running_job_that_honours_cancel():
    w = PlanningWorker()
    started = threading.Event()
    a, fa = make_job(until_cancelled(started))
    w.submit(a)
    assert started.wait(STUCK)
    w.stop()
    assert not w.thread.is_alive()
    assert isinstance(fa.error, PlanningCanceled) and len(fa.calls) == 1


def test_stop_of_an_idle_worker_ends_the_thread():
    w = PlanningWorker()
    assert w.idle and w.thread.is_alive()
    w.stop()
    assert not w.thread.is_alive()
    w.stop()                                        # twice is harmless


def test_idle_is_false_from_submit_until_finish_returned(worker):
    go, hold, entered = threading.Event(), threading.Event(), threading.Event()
    returned = []

    def finish(result, error):
        entered.set()
        hold.wait(STUCK)
        returned.append(result)

    def run(w, cancel):
        go.wait(STUCK)
        return "done"

    assert worker.idle and worker.running is None and worker.pending is None and worker.running_cancel is None
    job = Job(next(_SEQ), run, finish)
    worker.submit(job)
    assert not worker.idle                          # at once, whether pending or already running
    assert wait_for(lambda: worker.running is job)
    assert not worker.idle and worker.pending is None
    go.set()
    assert entered.wait(STUCK)
    for _ in range(20):                             # finish is blocked: still not idle
        assert not worker.idle and worker.running is job and job.finished
        time.sleep(0.005)
    assert returned == []
    hold.set()
    assert wait_for(lambda: worker.idle)
    assert returned == ["done"]                     # idle only once finish had returned
    assert worker.running is None and worker.running_cancel is None


def test_every_job_finished_exactly_once_under_concurrent_submits_and_cancels():
    w = PlanningWorker()
    rng = random.Random(7)
    jobs, lock = [], threading.Lock()

    def run(worker, cancel):
        cancel.wait(rng.choice((0.0, 0.0005, 0.002)))
        if rng.random() < 0.2:
            raise ValueError("failed")
        return "ok"

    def client(k):
        local = random.Random(k)
        for _ in range(60):
            job, finish = make_job(run)
            with lock:
                jobs.append((job, finish))
            w.submit(job)
            if local.random() < 0.3:
                w.cancel(job.seq)
            if local.random() < 0.1:
                time.sleep(0.001)

    clients = [threading.Thread(target=client, args=(k,)) for k in range(4)]
    for t in clients:
        t.start()
    for t in clients:
        t.join(STUCK)
    assert wait_for(lambda: w.idle)
    w.stop()
    assert not w.thread.is_alive()
    assert len(jobs) == 240
    for job, finish in jobs:
        assert len(finish.calls) == 1, f"job #{job.seq} finished {len(finish.calls)} times"
        result, error = finish.calls[0]
        assert (result is None) != (error is None)
    # The mix did happen: some jobs were cancelled or superseded, some ran to a result.
    outcomes = [type(f.calls[0][1]).__name__ for _, f in jobs]
    assert "PlanningCanceled" in outcomes and "NoneType" in outcomes


# ---------------------------------------------------------------- with the real planner

# The walled-in goal of test_node_cancel.py, in core coordinates (a 10 x 4 m world): every level
# searches the whole reachable lattice before giving up, about 40 s of CPU at max_resolution 16.
RING = [(7.6, 1.1, 9.4, 1.3), (7.6, 2.7, 9.4, 2.9), (7.6, 1.1, 7.8, 2.9), (9.2, 1.1, 9.4, 2.9)]
START = (1.0, 1.0, 0.0)
TRAPPED = (8.5, 2.0)
REACHABLE = (6.0, 3.5)
LONG = PlannerSettings(max_resolution=16, max_planning_time=60.0)
# Worker CPU [s] from the submit that cancels the long plan to the new plan's finish: the long plan
# stops at its next budget check and the new one takes milliseconds. Uncancelled, the worker would
# first spend tens of seconds finishing the long plan.
CANCEL_CPU_LIMIT = 1.0


def ring_world():
    return world_with(bounds=(0, 0, 10, 4), obstacles=[box(*b) for b in RING])


def plan_job(planner, goal, builds):
    def build():
        builds.append(1)
        return ring_world()

    def run(worker, cancel):
        world = worker.world("ring", build)
        return world, planner.plan(world, START, goal, cancel=cancel)
    return make_job(run)


def test_planner_job_reaches_finish_with_a_valid_path(worker):
    settings = PlannerSettings(max_planning_time=30.0)
    planner, builds = Planner(settings), []
    job, finish = plan_job(planner, REACHABLE, builds)
    worker.submit(job)
    (world, result), error = finish.wait()
    assert error is None and isinstance(result, PlanResult)
    assert_valid(result, world, START, REACHABLE, settings)


def test_new_submit_cancels_a_long_plan(worker):
    planner, builds = Planner(LONG), []
    a, fa = plan_job(planner, TRAPPED, builds)
    worker.submit(a)
    assert wait_for(lambda: worker.running is a), "the long plan did not start"
    cpu0 = thread_cpu(worker.thread)
    assert wait_for(lambda: thread_cpu(worker.thread) - cpu0 >= 0.3 or fa.done.is_set())
    assert not fa.done.is_set() and worker.running is a and not a.cancel.is_set(), \
        "the long plan finished too early for this test"

    at_cancel = thread_cpu(worker.thread)
    b, fb = plan_job(planner, REACHABLE, builds)
    worker.submit(b)
    assert a.cancel.is_set()
    (world, result), error = fb.wait()
    spent = thread_cpu(worker.thread) - at_cancel
    assert error is None and isinstance(result, PlanResult)
    assert_valid(result, world, START, REACHABLE, LONG)
    assert fa.result is None and isinstance(fa.error, PlanningCanceled), fa.error
    assert spent < CANCEL_CPU_LIMIT, f"worker CPU from the cancelling submit to B's finish: {spent:.2f} s"
    assert builds == [1]                            # one world for both: the key did not change
    assert wait_for(lambda: worker.idle)
    assert len(fa.calls) == len(fb.calls) == 1


# ------------------------------------------------------------------ the queue policy, priorities


@pytest.fixture
def queue_worker():
    w = PlanningWorker(name="test_queue_worker")
    assert w.policy == "queue"          # Nav2's planner_server semantics are the default
    yield w
    w.stop()


def test_queue_the_running_job_finishes_and_the_newest_pending_runs_next(queue_worker):
    w = queue_worker
    release, started = threading.Event(), threading.Event()
    a, fa = make_job(blocks_until(release, started))
    w.submit(a)
    assert started.wait(STUCK)
    b_ran, c_ran = [], []
    b, fb = make_job(returns("B", b_ran))
    c, fc = make_job(returns("C", c_ran))
    w.submit(b)
    assert not a.cancel.is_set() and w.pending is b
    w.submit(c)                                   # the newer pending replaces the older
    assert isinstance(fb.error, PlanningCanceled) and "superseded" in str(fb.error)
    assert w.pending is c and not a.cancel.is_set()
    release.set()
    assert fa.wait() == ("released", None)        # the running job's own result, not a cancel
    assert fc.wait() == ("C", None)
    assert b_ran == [] and c_ran == [w.thread]


def test_one_pending_job_per_slot_oldest_first(queue_worker):
    """As planner_server has one pending goal per action server: a topic goal waits in its own slot
    and does not replace a waiting action goal; each slot's newest waits; they run oldest first."""
    w = queue_worker
    release, started = threading.Event(), threading.Event()
    order = []
    a, fa = make_job(blocks_until(release, started), "compute_path_to_pose", priority=1)
    w.submit(a)
    assert started.wait(STUCK)
    b, fb = make_job(returns("B", order), "compute_path_to_pose", priority=1)
    route, fr = make_job(returns("R", order), "compute_path_through_poses", priority=1)
    t1, ft1 = make_job(returns("T1", order), "goal_pose", slot="topics")
    t2, ft2 = make_job(returns("T2", order), "start_pose", slot="topics")
    for job in (b, route, t1, t2):
        w.submit(job)
    # The second topic request replaced the first (same slot); the action goals both wait.
    assert isinstance(ft1.error, PlanningCanceled) and "superseded" in str(ft1.error)
    assert [j.seq for j in w.pending_jobs] == [b.seq, route.seq, t2.seq] and w.pending is b
    release.set()
    assert fa.wait() == ("released", None)
    assert fb.wait() == ("B", None) and fr.wait() == ("R", None) and ft2.wait() == ("T2", None)
    assert wait_for(lambda: w.idle) and len(order) == 3


def test_latest_never_cancels_a_running_job_of_higher_priority(worker):
    release, started = threading.Event(), threading.Event()
    a, fa = make_job(blocks_until(release, started), "compute_path_to_pose", priority=1)
    worker.submit(a)
    assert started.wait(STUCK)
    topic, ft = make_job(returns("T"), "goal_pose")
    worker.submit(topic)                          # waits behind the action goal, does not cancel it
    assert not a.cancel.is_set() and worker.pending is topic
    b, fb = make_job(returns("B"), "compute_path_to_pose", priority=1)
    worker.submit(b)                              # a newer action goal cancels a; the topic goal still waits
    assert a.cancel.is_set() and not ft.done.is_set()
    release.set()
    assert ft.wait() == ("T", None) and fb.wait() == ("B", None)


def test_cancel_all_and_a_policy_change(queue_worker):
    w = queue_worker
    started = threading.Event()
    a, fa = make_job(until_cancelled(started))
    w.submit(a)
    assert started.wait(STUCK)
    b, fb = make_job(returns("B"))
    w.submit(b)
    w.cancel_all("the planner was deactivated")
    assert "deactivated" in str(fb.error) and isinstance(fa.error, PlanningCanceled)
    assert "deactivated" in str(fa.error) or fa.result is None
    w.policy = "latest"
    assert w.policy == "latest"
    with pytest.raises(ValueError, match="policy must be one of queue, latest"):
        w.policy = "fifo"
