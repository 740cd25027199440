"""The racket's helper thread kept between runs: one per calling thread, and a working one in a
forked child (a sweep's worker process), whose parent's threads do not exist there."""

import multiprocessing
import threading

import pytest

from backhand.simulation.trial import racket_thread


def test_a_thread_keeps_its_helper_and_another_thread_gets_its_own():
    first = racket_thread()
    assert racket_thread() is first
    assert first.submit(threading.get_ident).result(timeout=10) != threading.get_ident()
    other = []
    worker = threading.Thread(target=lambda: other.append(racket_thread()))
    worker.start()
    worker.join()
    assert other[0] is not first


def _child(queue):
    queue.put(racket_thread().submit(lambda: 6 * 7).result(timeout=10))


@pytest.mark.skipif("fork" not in multiprocessing.get_all_start_methods(), reason="no fork on this platform")
def test_a_forked_child_gets_a_helper_that_runs():
    racket_thread().submit(lambda: None).result(timeout=10)  # the parent's helper exists
    context = multiprocessing.get_context("fork")
    queue = context.Queue()
    child = context.Process(target=_child, args=(queue,))
    child.start()
    child.join(timeout=30)
    if child.is_alive():
        child.kill()
        pytest.fail("the forked child's run waited on a helper thread that does not exist there")
    assert child.exitcode == 0
    assert queue.get(timeout=5) == 42
