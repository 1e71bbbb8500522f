"""Spinning in batches: a stop ends a busy batch at once, and an idle one ends by itself."""

import time

import pytest
from rclpy.node import Node

from wrist_singularity.nodes.executors import BatchStop, EXECUTORS, make_executor, spin_batches

BUSY_CALLS = 30


def busy_node(context, stop, calls):
    # each callback takes longer than the timer's period, so the executor is never idle
    node = Node('busy', context=context)

    def work():
        calls.append(time.monotonic())
        time.sleep(0.002)
        if len(calls) == BUSY_CALLS:
            stop.set_result()

    node.create_timer(0.001, work)
    return node


@pytest.mark.parametrize('name', EXECUTORS)
def test_a_stop_ends_a_busy_batch_after_the_running_callback(context, name):
    executor = make_executor(name, context)
    stop, calls = BatchStop(), []
    node = busy_node(context, stop, calls)
    executor.add_node(node)
    start = time.monotonic()
    try:
        spin_batches(executor, lambda: not stop.done() and time.monotonic() - start < 10.0,
                     stop)
        assert len(calls) == BUSY_CALLS
    finally:
        executor.shutdown()
        node.destroy_node()


@pytest.mark.parametrize('name', EXECUTORS)
def test_an_idle_batch_ends_after_its_wait(context, name):
    executor = make_executor(name, context)
    node = Node('idle', context=context)
    executor.add_node(node)
    batches = []
    try:
        spin_batches(executor, lambda: batches.append(time.monotonic()) or len(batches) < 4,
                     batch=0.05)
        gaps = [b - a for a, b in zip(batches[:-1], batches[1:])]
        assert len(gaps) == 3
        assert all(0.04 <= gap < 1.0 for gap in gaps)
    finally:
        executor.shutdown()
        node.destroy_node()


def test_a_batch_stop_calls_back_once_asked_and_forgets_on_request():
    stop, seen = BatchStop(), []

    def kept(done):
        seen.append(('kept', done))

    def removed(done):
        seen.append(('removed', done))

    stop.add_done_callback(kept)
    stop.add_done_callback(removed)
    stop.remove_done_callback(removed)
    stop.remove_done_callback(removed)
    assert not stop.done() and seen == []
    stop.set_result()
    assert stop.done() and seen == [('kept', stop)]
    stop.add_done_callback(removed)
    assert seen == [('kept', stop), ('removed', stop)]
