"""A notebook stopped at its time limit: nbclient's polls fail on the removed client or socket, and
the book drops those tracebacks (the book's own line says what happened); every other is reported."""
from __future__ import annotations

import asyncio

from workbook.teaching.book import _quiet_stopped_kernels


class _Loop:
    def __init__(self):
        self.reported = []

    def default_exception_handler(self, context):
        self.reported.append(context)


def _failed_task(coro_func, exc):
    loop = asyncio.new_event_loop()
    try:
        task = loop.create_task(coro_func())
        loop.run_until_complete(asyncio.gather(task, return_exceptions=True))
        return {"message": "Task exception was never retrieved", "exception": exc, "future": task}
    finally:
        loop.close()


async def _async_poll_kernel_alive():          # the name of nbclient's background poll
    raise AssertionError


async def _other_task():
    raise AssertionError


class ZMQError(Exception):                  # named as pyzmq's: a socket closed under the poll
    pass


def test_the_stopped_kernels_poll_is_dropped():
    loop = _Loop()
    _quiet_stopped_kernels(loop, _failed_task(_async_poll_kernel_alive, AssertionError()))
    _quiet_stopped_kernels(loop, _failed_task(_async_poll_kernel_alive, ZMQError("Socket operation on non-socket")))
    assert loop.reported == []


def test_any_other_task_failure_is_reported():
    loop = _Loop()
    other = _failed_task(_other_task, AssertionError())
    poll_other_error = _failed_task(_async_poll_kernel_alive, RuntimeError("zmq"))
    no_task = {"message": "socket error", "exception": OSError()}
    for context in (other, poll_other_error, no_task):
        _quiet_stopped_kernels(loop, context)
    assert loop.reported == [other, poll_other_error, no_task]
