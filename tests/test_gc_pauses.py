"""The garbage collector's pauses, counted and timed per generation from start to stop."""

from __future__ import annotations

import gc

from puma_runtime.gc_pauses import GcPauses, process_pauses, untimed_collect


def test_each_collection_is_counted_and_timed_in_its_generation() -> None:
    pauses = GcPauses()
    pauses.start()
    pauses.start()  # a second start adds no second callback
    try:
        gc.collect(0)
        gc.collect(2)
    finally:
        pauses.stop()
    assert pauses.collections[0] >= 1 and pauses.collections[2] >= 1
    assert pauses.longest_ns[2] > 0
    values = pauses.as_values()
    assert len(values["gc_collections"].split()) == len(values["gc_longest_ms"].split()) == 3


def test_after_stop_collections_are_no_longer_counted() -> None:
    pauses = GcPauses()
    pauses.start()
    pauses.stop()
    gc.collect()
    assert pauses.collections == [0, 0, 0]
    assert pauses.as_values() == {"gc_collections": "0 0 0",
                                  "gc_longest_ms": "0.000 0.000 0.000"}


def test_the_start_up_collection_is_not_counted() -> None:
    pauses = GcPauses()
    pauses.start()
    try:
        untimed_collect()
    finally:
        pauses.stop()
    assert pauses.collections == [0, 0, 0]


def test_a_process_has_one_timer_of_its_collections_however_many_nodes_ask() -> None:
    first = process_pauses()
    assert process_pauses() is first
    assert sum(callback == first._on_gc for callback in gc.callbacks) == 1
