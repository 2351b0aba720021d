"""Shared pytest setup.

DDS defaults come first, before anything can import rclpy: shared-memory transport only (no
UDP off this machine) and a non-default domain, unless the caller chose otherwise. The Makefile
and .ci/run set the same; this makes a bare `pytest` just as safe.

rclpy is imported only inside the fixtures, so pure-core tests never load ROS.
"""
import os
import time

import pytest

os.environ.setdefault('FASTDDS_BUILTIN_TRANSPORTS', 'SHM')
os.environ.setdefault('ROS_DOMAIN_ID', '42')

# Every hypothesis test draws the same examples on every run, so CI cannot meet a case that the
# developer's runs never did (the Dubins sweep once drew a pose 1e-12 from the start in CI-like runs).
from hypothesis import settings as _hypothesis_settings  # noqa: E402

_hypothesis_settings.register_profile("terrain_planner", derandomize=True)
_hypothesis_settings.load_profile("terrain_planner")


def _no_local_constants():
    # Hypothesis also draws numbers it finds in the project's imported modules ("local constants"),
    # so a test's examples depended on which modules the run had imported: the footprint property
    # found 13 paths alone and 9 in the full suite. Without them every run draws the same examples.
    # (An internal of hypothesis, pinned in scripts/requirements-ros-venv.txt; skipped if it moves.)
    try:
        from hypothesis.internal.conjecture import providers
    except ImportError:
        return
    if hasattr(providers, "_get_local_constants") and hasattr(providers, "Constants"):
        empty = providers.Constants()
        providers._get_local_constants = lambda: empty


_no_local_constants()


def pytest_configure(config):
    # lark (used by rosidl's parser, which rclpy loads) imports the deprecated sre_* modules.
    config.addinivalue_line('filterwarnings', "ignore:module 'sre_:DeprecationWarning")


@pytest.fixture
def ros_context():
    """A private, initialised rclpy Context; shut down after the test.

    Create nodes with ``rclpy.create_node(name, context=ros_context)``.
    """
    import rclpy
    from rclpy.context import Context

    ctx = Context()
    rclpy.init(context=ctx)
    try:
        yield ctx
    finally:
        ctx.try_shutdown()


@pytest.fixture
def ros_executor(ros_context):
    """A SingleThreadedExecutor on ``ros_context``; shut down after the test."""
    from rclpy.executors import SingleThreadedExecutor

    executor = SingleThreadedExecutor(context=ros_context)
    try:
        yield executor
    finally:
        executor.shutdown()


@pytest.fixture
def spin_until():
    """``spin_until(executor, predicate, timeout=10.0, step=None)`` -> bool.

    Spins the executor until ``predicate()`` is true or ``timeout`` seconds pass; returns the
    last value of ``predicate()``. ``step`` (callable) runs before each spin, e.g. to re-publish
    while discovery is still matching publisher and subscription.
    """
    def spin(executor, predicate, timeout=10.0, step=None):
        deadline = time.monotonic() + timeout
        while not predicate() and time.monotonic() < deadline:
            if step is not None:
                step()
            executor.spin_once(timeout_sec=0.05)
        return bool(predicate())

    return spin


@pytest.fixture
def harness(ros_context, ros_executor):
    """A :class:`node_harness.Harness`: the planner node's peer on the test's private context."""
    from node_harness import Harness

    h = Harness(ros_context, ros_executor)
    try:
        yield h
    finally:
        h.close()


@pytest.fixture
def threaded_harness(ros_context):
    """A :class:`node_harness.Harness` on a MultiThreadedExecutor (as ``make demo`` runs the node):
    the inputs' callback group runs beside the lifecycle's and the actions'."""
    from rclpy.executors import MultiThreadedExecutor

    from node_harness import Harness

    executor = MultiThreadedExecutor(num_threads=4, context=ros_context)
    h = Harness(ros_context, executor)
    try:
        yield h
    finally:
        h.close()
        executor.shutdown()


class _TransformException(Exception):
    """The stand-in tf2_ros's TransformException."""


@pytest.fixture
def fake_tf2(monkeypatch):
    """A stand-in ``tf2_ros`` module (no PyPI wheel has it) with the three names the node uses and
    their signatures: buffers answer from ``module.table`` ((target, source) -> TransformStamped) and
    log their lookups (target, source, time [ns], timeout [ns]); listeners are kept in
    ``module.listeners``."""
    import sys
    import types

    module = types.ModuleType("tf2_ros")
    module.table, module.lookups, module.listeners = {}, [], []
    module.TransformException = _TransformException

    class Buffer:
        def lookup_transform(self, target, source, time, timeout=None):
            module.lookups.append((target, source, time.nanoseconds, timeout.nanoseconds))
            if (target, source) not in module.table:
                raise _TransformException(f'"{source}" passed to lookupTransform argument source_frame does not '
                                          'exist.')
            return module.table[(target, source)]

    class TransformListener:
        def __init__(self, buffer, node):
            self.buffer, self.node, self.unregistered = buffer, node, False
            module.listeners.append(self)

        def unregister(self):
            self.unregistered = True

    module.Buffer, module.TransformListener = Buffer, TransformListener
    monkeypatch.setitem(sys.modules, "tf2_ros", module)
    return module
