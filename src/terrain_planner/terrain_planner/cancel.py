"""Cancellation with a reason: who cancelled a plan, for its CANCELED message.

A :class:`CancelToken` is a ``threading.Event`` (the planner only asks
``is_set()``), so plain events still work wherever a token is taken; the token
adds the sentence that the planner puts in its ``PlanningCanceled``.
"""

from __future__ import annotations

import threading


class CancelToken(threading.Event):
    """A cancel flag that remembers why it was set.

    The first reason given wins: a client's cancel that lands after a newer
    request superseded the plan does not rewrite why the plan stopped.
    """

    def __init__(self) -> None:
        super().__init__()
        self._reason = ""
        self._reason_lock = threading.Lock()

    def cancel(self, reason: str) -> None:
        """Set the flag, with the sentence that says who cancelled and why."""
        with self._reason_lock:
            if not self._reason:
                self._reason = str(reason)
        self.set()

    @property
    def reason(self) -> str:
        """Why the flag was set ('' when it was set without a reason, or not at all)."""
        with self._reason_lock:
            return self._reason


def cancel_reason(cancel, default: str = "planning was canceled") -> str:
    """The reason a cancel flag carries, or ``default`` for a plain event."""
    reason = cancel.reason if isinstance(cancel, CancelToken) else ""
    return reason or default
