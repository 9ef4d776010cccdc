"""The replay library (no ROS): topic selection, remapping, QoS, window, and the wall schedule.

Time is made up: a :class:`FakeClock` the test advances, so every due time is exact.
"""

from __future__ import annotations

import io
import random
from collections.abc import Iterable, Iterator

import pytest

from puma_bag import BagMessage, BagReader, BagWriter, TopicInfo, offered_qos_yaml
from puma_bag.replay import (
    DEFAULT_QOS,
    POLL_BUDGET_NS,
    Playback,
    ReplayError,
    ReplayOptions,
    ReplayPlan,
    Scheduler,
    parse_remap,
    plan_replay,
    playback_qos,
)
from puma_bag.replay.playback import CATCH_UP_GAP_NS, READ_AHEAD_NS
from puma_msgs_py.qos import LATCHED, LOOP, QosSpec, offered_qos_profiles_yaml

MS = 1_000_000
S = 1_000_000_000
T0 = 50 * S  # the recordings start at log time 50 s


class FakeClock:
    """A monotonic clock (ns) that moves only when told; ``step`` is added on every read."""

    def __init__(self, now: int = 1_000 * S, step: int = 0) -> None:
        self.now = now
        self.step = step

    def __call__(self) -> int:
        self.now += self.step
        return self.now

    def advance(self, ns: int) -> None:
        self.now += ns


def info(name: str, count: int = 10, qos: str | None = None, type_: str = "std_msgs/msg/Int32",
         ) -> TopicInfo:
    text = offered_qos_profiles_yaml(LOOP) if qos is None else qos
    return TopicInfo(name, type_, count, "cdr", text, "")


TOPICS = {
    name: info(name)
    for name in ("/joint_states", "/clock", "/board/joint1/sensors", "/board/joint2/sensors",
                 "/board/joint1/command", "/diagnostics")
}


def plan_of(options: ReplayOptions, topics: dict[str, TopicInfo] | None = None) -> ReplayPlan:
    return plan_replay(TOPICS if topics is None else topics, T0, T0 + 2 * S, options)


# -- options ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"rate": 0.0}, r"rate 0\.0 must be > 0"),
        ({"rate": -2.0}, r"rate -2\.0 must be > 0"),
        ({"rate": float("nan")}, r"rate nan is not a finite number"),
        ({"start_offset": -1.0}, r"start_offset -1\.0 s must be >= 0"),
        ({"duration": 0.0}, r"duration 0\.0 s must be > 0"),
        ({"delay": float("inf")}, r"delay inf is not a finite number"),
        ({"delay": 1e300}, r"delay 1e\+300 s is beyond 86400 s"),  # was an OverflowError
        ({"start_offset": 1e20}, r"start_offset 1e\+20 s is beyond 86400 s"),
        ({"duration": 1e20}, r"duration 1e\+20 s is beyond 86400 s"),
        ({"clock_hz": 0.0}, r"clock_hz 0\.0 s must be > 0"),
        ({"topics": ("/a[",)}, r"topics pattern '/a\[' is not a regular expression"),
        ({"exclude": ("",)}, r"exclude pattern '' is not a topic name or a regex"),
        ({"remap": (("/a", "/b"), ("/a", "/c"))}, r"remap names '/a' more than once"),
    ],
)
def test_bad_options_are_refused_naming_the_value(kwargs: dict[str, object], match: str) -> None:
    with pytest.raises(ReplayError, match=match):
        ReplayOptions(**kwargs)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("/a=/b", r"'/a=/b' is not of the form /old:=/new"),
        ("a:=/b", r"'a' is not an absolute topic name"),
        ("/a:=/b c", r"'/b c' is not an absolute topic name"),
        ("/a:=", r"'' is not an absolute topic name"),
    ],
)
def test_malformed_remaps_are_refused(text: str, match: str) -> None:
    with pytest.raises(ReplayError, match=match):
        parse_remap(text)


def test_a_remap_splits_into_old_and_new_names() -> None:
    assert parse_remap("/joint_states:=/replay/joint_states") == (
        "/joint_states", "/replay/joint_states",
    )


def test_replay_errors_are_value_errors_for_the_cli() -> None:
    assert issubclass(ReplayError, ValueError)


# -- selection ----------------------------------------------------------------------------


def test_by_default_every_topic_but_the_recorded_clock_is_replayed() -> None:
    plan = plan_of(ReplayOptions())
    assert set(plan.names) == set(TOPICS) - {"/clock"}
    assert plan.clock_dropped


def test_without_clock_the_recorded_clock_is_replayed_like_any_topic() -> None:
    plan = plan_of(ReplayOptions(clock=False))
    assert "/clock" in plan.names and not plan.clock_dropped


def test_topics_are_names_or_regexes_matched_against_the_whole_name() -> None:
    plan = plan_of(ReplayOptions(topics=("/joint_states", "/board/joint./sensors", "/diag")))
    # "/diag" is not a whole name: it selects nothing (and is reported).
    assert plan.names == ("/board/joint1/sensors", "/board/joint2/sensors", "/joint_states")
    assert "topics pattern '/diag' matches no topic of the recording" in plan.notes


def test_exclude_regex_removes_topics_from_the_selection() -> None:
    plan = plan_of(ReplayOptions(exclude=("/board/.*",)))
    assert plan.names == ("/diagnostics", "/joint_states")


def test_topics_without_messages_are_not_replayed() -> None:
    topics = {**TOPICS, "/upper/goal": info("/upper/goal", count=0)}
    assert "/upper/goal" not in plan_of(ReplayOptions(), topics).names


def test_a_selection_that_leaves_nothing_is_refused() -> None:
    with pytest.raises(ReplayError, match=r"no topic to replay.*exclude=\['.\*'\]"):
        plan_of(ReplayOptions(exclude=(".*",)))


def test_only_the_clock_selected_with_clock_on_leaves_nothing_to_replay() -> None:
    with pytest.raises(ReplayError, match="no topic to replay"):
        plan_of(ReplayOptions(topics=("/clock",)))


# -- remapping ----------------------------------------------------------------------------


def test_remap_changes_the_output_name_only() -> None:
    plan = plan_of(ReplayOptions(remap=(("/joint_states", "/replay/joint_states"),)))
    outputs = {t.name: t.output for t in plan.topics}
    assert outputs["/joint_states"] == "/replay/joint_states"
    assert outputs["/diagnostics"] == "/diagnostics"


def test_remap_of_a_topic_the_recording_lacks_is_refused() -> None:
    with pytest.raises(ReplayError, match=r"remap /nope:=/x: /nope is not a topic of the rec"):
        plan_of(ReplayOptions(remap=(("/nope", "/x"),)))


def test_remap_of_two_topics_onto_one_name_is_refused() -> None:
    with pytest.raises(ReplayError, match=r"sends /joint_states to /diagnostics, which is also"):
        plan_of(ReplayOptions(remap=(("/joint_states", "/diagnostics"),)))


def test_remap_onto_the_published_clock_is_refused() -> None:
    with pytest.raises(ReplayError, match=r"to /clock, which is also the published /clock"):
        plan_of(ReplayOptions(remap=(("/joint_states", "/clock"),)))


# -- window -------------------------------------------------------------------------------


def test_the_default_window_is_the_whole_recording_end_inclusive() -> None:
    plan = plan_of(ReplayOptions())
    assert (plan.start_ns, plan.end_ns) == (T0, T0 + 2 * S + 1)


def test_start_offset_and_duration_cut_the_window() -> None:
    plan = plan_of(ReplayOptions(start_offset=0.5, duration=0.25))
    assert (plan.start_ns, plan.end_ns) == (T0 + 500 * MS, T0 + 750 * MS)


def test_a_duration_past_the_end_stops_at_the_last_message() -> None:
    plan = plan_of(ReplayOptions(start_offset=1.5, duration=10.0))
    assert plan.end_ns == T0 + 2 * S + 1


def test_a_start_offset_beyond_the_last_message_is_refused() -> None:
    with pytest.raises(ReplayError, match=r"start_offset 2\.5 s is beyond the end .*2\.000 s"):
        plan_of(ReplayOptions(start_offset=2.5))


def test_a_recording_without_messages_is_refused() -> None:
    with pytest.raises(ReplayError, match="has no messages"):
        plan_replay(TOPICS, None, None, ReplayOptions())


# -- QoS ----------------------------------------------------------------------------------


@pytest.mark.parametrize("spec", [LOOP, LATCHED])
def test_a_single_recorded_offer_is_offered_again(spec: QosSpec) -> None:
    assert playback_qos("/t", offered_qos_profiles_yaml(spec)) == (spec, [])


def test_mixed_reliability_offers_best_effort_and_says_so() -> None:
    best_effort = QosSpec(reliability="best_effort", durability="volatile", depth=5)
    qos, notes = playback_qos("/t", offered_qos_profiles_yaml([LOOP, best_effort]))
    assert (qos.reliability, qos.durability, qos.depth) == ("best_effort", "volatile", 10)
    assert notes == ["/t: recorded publishers offered ['best_effort', 'reliable'] reliability; "
                     "offering best_effort"]


def test_transient_local_only_when_every_publisher_offered_it() -> None:
    qos, notes = playback_qos("/t", offered_qos_profiles_yaml([LATCHED, LOOP]))
    assert qos.durability == "volatile"
    assert "durability; offering volatile" in notes[0]


def test_version_8_integer_policies_are_understood() -> None:
    # metadata v8 wrote rmw enums: history 1 = keep_last, reliability 2 = best_effort,
    # durability 1 = transient_local.
    qos, _ = playback_qos("/t", offered_qos_profiles_yaml(LATCHED, version=8).replace(
        "reliability: 1", "reliability: 2"))
    assert (qos.reliability, qos.durability, qos.depth) == ("best_effort", "transient_local", 1)


def test_discovery_profiles_with_unknown_history_get_the_default_depth() -> None:
    # ros2 bag record stores what Fast DDS discovery reports: history unknown, depth 0.
    text = offered_qos_profiles_yaml(LATCHED).replace("keep_last", "unknown").replace(
        "depth: 1", "depth: 0")
    qos, _ = playback_qos("/t", text)
    assert (qos.history, qos.depth, qos.durability) == ("keep_last", 10, "transient_local")


def test_the_strictest_recorded_deadline_is_offered() -> None:
    a = QosSpec(reliability="reliable", durability="volatile", depth=1, deadline_ns=20 * MS)
    b = QosSpec(reliability="reliable", durability="volatile", depth=3, deadline_ns=5 * MS)
    qos, _ = playback_qos("/t", offered_qos_profiles_yaml([a, b, LOOP]))
    assert (qos.deadline_ns, qos.depth) == (5 * MS, 10)


def test_no_recorded_offer_gives_the_default_profile() -> None:
    assert playback_qos("/t", "") == (DEFAULT_QOS, [])


def test_unreadable_recorded_qos_gives_the_default_and_a_note() -> None:
    qos, notes = playback_qos("/t", "- {history: keep_last}")
    assert qos == DEFAULT_QOS
    assert notes[0].startswith("/t: unreadable recorded QoS")


def test_empty_offer_list_from_the_library_writer_gives_the_default() -> None:
    assert playback_qos("/t", offered_qos_yaml([]))[0] == DEFAULT_QOS


# -- scheduler ----------------------------------------------------------------------------


def test_messages_are_due_at_start_plus_log_offset_over_rate() -> None:
    scheduler = Scheduler(T0, 7 * S, rate=4.0)
    # 2 s of log after t0 at rate 4 → 0.5 s of wall after the start.
    assert scheduler.due(T0 + 2 * S) == 7 * S + 500 * MS
    assert scheduler.position(7 * S + 500 * MS) == T0 + 2 * S


def test_pausing_holds_the_position_and_resuming_delays_what_is_left() -> None:
    scheduler = Scheduler(T0, 0, rate=1.0)
    scheduler.pause(300 * MS)
    assert scheduler.due(T0 + S) is None
    assert scheduler.position(900 * MS) == T0 + 300 * MS
    scheduler.resume(1_300 * MS)  # paused 1 s: everything after is due 1 s later
    assert scheduler.due(T0 + S) == 2 * S


def test_a_rate_change_keeps_the_position_continuous() -> None:
    scheduler = Scheduler(T0, 0, rate=1.0)
    scheduler.set_rate(2.0, 400 * MS)
    # At 0.4 s wall the position is 0.4 s of log; the rest goes twice as fast.
    assert scheduler.position(400 * MS) == T0 + 400 * MS
    assert scheduler.due(T0 + S) == 400 * MS + 300 * MS


def test_a_rate_change_during_the_start_delay_keeps_the_delay() -> None:
    scheduler = Scheduler(T0, 2 * S, rate=1.0)
    scheduler.set_rate(2.0, S)
    assert scheduler.due(T0 + S) == 2 * S + 500 * MS


def test_seeking_moves_the_position_at_once() -> None:
    scheduler = Scheduler(T0, 0, rate=1.0)
    scheduler.seek(T0 + 5 * S, 100 * MS)
    assert scheduler.position(100 * MS) == T0 + 5 * S
    assert scheduler.due(T0 + 6 * S) == 1_100 * MS


def test_the_scheduler_refuses_a_bad_rate() -> None:
    scheduler = Scheduler(T0, 0, rate=1.0)
    with pytest.raises(ReplayError, match=r"rate 0 must be > 0"):
        scheduler.set_rate(0, 0)
    assert scheduler.rate == 1.0


# -- playback -----------------------------------------------------------------------------


def messages(times_ms: Iterable[int], topic: str = "/joint_states") -> list[BagMessage]:
    return [BagMessage(topic, "std_msgs/msg/Int32", T0 + t * MS, T0 + t * MS, b"m%d" % t)
            for t in times_ms]


class Source:
    """``source(start)``: the recorded messages in [start, end); counts messages handed out."""

    def __init__(self, recorded: list[BagMessage], end_ns: int) -> None:
        self.recorded = recorded
        self.end_ns = end_ns
        self.taken = 0

    def __call__(self, start_ns: int) -> Iterator[BagMessage]:
        for message in self.recorded:
            if start_ns <= message.log_time < self.end_ns:
                self.taken += 1
                yield message


def playback(
    times_ms: list[int], clock: FakeClock, **options: object
) -> tuple[Playback, list[tuple[int, bytes]], Source]:
    """A playback of messages at ``times_ms`` after T0; emits go to a list of (wall, data)."""
    recorded = messages(times_ms)
    topics = {"/joint_states": info("/joint_states", len(recorded))}
    opts = ReplayOptions(**options)  # type: ignore[arg-type]
    plan = plan_replay(topics, recorded[0].log_time, recorded[-1].log_time, opts)
    source = Source(recorded, plan.end_ns)
    return Playback(source, plan, opts, clock), [], source


def run(pb: Playback, clock: FakeClock, out: list[tuple[int, bytes]], tick: int = MS,
        limit: int = 100_000) -> None:
    """Poll every ``tick`` ns of fake time until finished (at most ``limit`` polls)."""
    for _ in range(limit):
        if pb.poll(lambda _topic, data: out.append((clock.now, data))):
            return
        clock.advance(tick)
    raise AssertionError("playback did not finish")


def test_each_message_is_published_at_its_due_time_in_log_order() -> None:
    clock = FakeClock()
    pb, out, _ = playback([0, 10, 10, 35, 100], clock, rate=2.0)
    start = clock.now
    run(pb, clock, out, tick=MS // 2)
    # Due at start + t/2 (rate 2): 0, 5, 5, 17.5, 50 ms; polled every 0.5 ms → exactly then.
    assert [(w - start) for w, _ in out] == [0, 5 * MS, 5 * MS, 17_500_000, 50 * MS]
    assert [d for _, d in out] == [b"m0", b"m10", b"m10", b"m35", b"m100"]
    assert pb.stats.published == 5 and pb.stats.late == 0 and pb.finished


def test_nothing_is_published_before_it_is_due() -> None:
    clock = FakeClock()
    pb, out, _ = playback([0, 100], clock)
    pb.poll(lambda _t, d: out.append((clock.now, d)))
    clock.advance(99 * MS)
    pb.poll(lambda _t, d: out.append((clock.now, d)))
    assert len(out) == 1
    assert pb.next_due_ns() == clock.now + MS


def test_the_schedule_starts_at_the_first_poll_not_at_construction() -> None:
    clock = FakeClock()
    pb, out, _ = playback([0, 10], clock)
    clock.advance(3 * S)  # e.g. the executor took 3 s to start spinning
    run(pb, clock, out)
    assert out[1][0] - out[0][0] == 10 * MS
    assert pb.stats.late == 0


def test_controls_before_the_first_poll_apply_from_the_start() -> None:
    clock = FakeClock()
    pb, out, _ = playback([0, 10, 20], clock, start_paused=True)
    pb.resume()  # e.g. ``paused`` set false before the executor spins
    pb.seek(0.01)
    clock.advance(S)
    assert pb.position_ns() == T0 + 10 * MS  # not started: the position has not moved
    start = clock.now
    run(pb, clock, out)
    assert [(w - start, d) for w, d in out] == [(0, b"m10"), (10 * MS, b"m20")]


def test_a_scheduler_not_started_has_nothing_due() -> None:
    scheduler = Scheduler(T0, None, rate=1.0)
    assert scheduler.due(T0) is None and scheduler.position(10 * S) == T0
    scheduler.start(2 * S)
    scheduler.start(3 * S)  # once started, start does nothing
    assert scheduler.due(T0 + S) == 3 * S


def test_messages_published_more_than_5_ms_after_due_are_counted_late() -> None:
    clock = FakeClock()
    pb, out, _ = playback([0, 10, 20], clock)
    pb.poll(lambda _t, d: out.append((clock.now, d)))  # m0 at start: on time
    clock.advance(15 * MS)  # m10 (due at 10 ms) exactly 5 ms late: not "more than 5 ms"
    pb.poll(lambda _t, d: out.append((clock.now, d)))
    clock.advance(11 * MS)  # m20 (due at 20 ms) published at 26 ms: 6 ms late
    pb.poll(lambda _t, d: out.append((clock.now, d)))
    assert pb.stats.published == 3
    assert pb.stats.late == 1
    assert pb.stats.worst_late_ns == 6 * MS


def test_the_delay_holds_the_first_message_back() -> None:
    clock = FakeClock()
    pb, out, _ = playback([0, 10], clock, delay=0.5)
    start = clock.now
    run(pb, clock, out)
    assert [w - start for w, _ in out] == [500 * MS, 510 * MS]


def test_start_paused_publishes_nothing_until_resumed() -> None:
    clock = FakeClock()
    pb, out, _ = playback([0, 10], clock, start_paused=True)
    for _ in range(50):
        pb.poll(lambda _t, d: out.append((clock.now, d)))
        clock.advance(10 * MS)
    assert out == [] and pb.paused
    resumed = clock.now
    pb.resume()
    run(pb, clock, out)
    assert [w - resumed for w, _ in out] == [0, 10 * MS]


def test_pause_in_the_middle_loses_nothing_and_counts_nothing_late() -> None:
    clock = FakeClock()
    pb, out, _ = playback(list(range(0, 100, 5)), clock)
    for _ in range(40):
        pb.poll(lambda _t, d: out.append((clock.now, d)))
        clock.advance(MS)
    pb.pause()
    clock.advance(5 * S)
    pb.resume()
    run(pb, clock, out)
    assert [d for _, d in out] == [b"m%d" % t for t in range(0, 100, 5)]
    assert pb.stats.late == 0


def test_a_seek_plays_on_from_the_position_given() -> None:
    clock = FakeClock()
    pb, out, _ = playback(list(range(0, 1000, 100)), clock)
    pb.poll(lambda _t, d: out.append((clock.now, d)))  # m0
    pb.seek(0.65)  # s after the first message: the next is m700
    run(pb, clock, out)
    assert [d for _, d in out] == [b"m0", b"m700", b"m800", b"m900"]


@pytest.mark.parametrize("position", [-0.1, 0.95, 100.0])
def test_a_seek_outside_the_window_is_refused_naming_it(position: float) -> None:
    clock = FakeClock()
    pb, _, _ = playback(list(range(0, 1000, 100)), clock, start_offset=0.1, duration=0.8)
    with pytest.raises(ReplayError, match=rf"seek position {position} s is outside .*"
                                          r"\[0\.100, 0\.900\] s"):
        pb.check_seek(position)


def test_a_seek_after_the_end_plays_again() -> None:
    clock = FakeClock()
    pb, out, _ = playback([0, 10, 20], clock)
    run(pb, clock, out)
    pb.seek(0.01)
    assert not pb.finished
    run(pb, clock, out)
    assert [d for _, d in out] == [b"m0", b"m10", b"m20", b"m10", b"m20"]


def test_loop_starts_the_window_again_and_counts_loops() -> None:
    clock = FakeClock()
    pb, out, _ = playback([0, 10, 20], clock, loop=True)
    for _ in range(75):
        pb.poll(lambda _t, d: out.append((clock.now, d)))
        clock.advance(MS)
    # 75 ms of wall at rate 1 over a 20 ms window: passes start at 0, 20, 40, 60 ms.
    assert [d for _, d in out][:7] == [b"m0", b"m10", b"m20", b"m0", b"m10", b"m20", b"m0"]
    assert pb.stats.loops == 3 and not pb.finished


def test_turning_loop_off_ends_at_the_end_of_the_pass() -> None:
    clock = FakeClock()
    pb, out, _ = playback([0, 10, 20], clock, loop=True)
    for _ in range(25):
        pb.poll(lambda _t, d: out.append((clock.now, d)))
        clock.advance(MS)
    pb.loop = False
    run(pb, clock, out)
    assert len(out) == 6 and pb.stats.loops == 1


def test_a_rate_change_mid_way_speeds_up_what_is_left() -> None:
    clock = FakeClock()
    pb, out, _ = playback([0, 100, 200], clock)
    start = clock.now
    pb.poll(lambda _t, d: out.append((clock.now, d)))
    clock.advance(50 * MS)
    pb.set_rate(5.0)  # position 50 ms; 50 ms and 150 ms of log left → 10 and 30 ms of wall
    run(pb, clock, out, tick=MS // 10)
    assert [w - start for w, _ in out] == [0, 60 * MS, 80 * MS]


def test_one_poll_stops_after_its_budget_so_other_callbacks_run() -> None:
    clock = FakeClock(step=MS)  # every clock read takes 1 ms: a slow publisher
    pb, out, _ = playback([0] * 50, clock)
    pb.poll(lambda _t, d: out.append((clock.now, d)))
    # Two reads per message (lateness, then the budget): ~2 ms each, 10 ms budget.
    assert 0 < len(out) <= POLL_BUDGET_NS // (2 * MS) + 1


def test_after_a_stall_the_backlog_goes_out_in_bursts_of_half_the_qos_depth() -> None:
    clock = FakeClock()
    pb, out, _ = playback(list(range(0, 100, 2)), clock)  # 50 messages, depth 10 (LOOP)
    pb.poll(lambda _t, d: out.append((clock.now, d)))
    clock.advance(29 * MS)  # a 29 ms stall: m2 … m28 (14 messages) are due, most late
    sizes = []
    for _ in range(4):
        before = len(out)
        pb.poll(lambda _t, d: out.append((clock.now, d)))
        pb.poll(lambda _t, d: out.append((clock.now, d)))  # at once: within the gap, nothing
        sizes.append(len(out) - before)
        clock.advance(CATCH_UP_GAP_NS)
    # Bursts of 5 (depth 10 // 2) at 29, 29.5 and 30 ms (m30 is due by then); at 30.5 ms it
    # has caught up: m32 is due at 32 ms.
    assert sizes == [5, 5, 5, 0]
    assert [d for _, d in out] == [b"m%d" % t for t in range(0, 32, 2)]


def test_a_fast_topic_catches_up_in_bursts_of_two_ticks_of_playing() -> None:
    clock = FakeClock()
    pb, out, _ = playback(list(range(0, 100, 2)), clock, rate=10.0)
    pb.poll(lambda _t, d: out.append((clock.now, d)))
    clock.advance(20 * MS)  # everything (49 more) is due and late
    pb.poll(lambda _t, d: out.append((clock.now, d)))
    # 50 messages over 98 ms of log at rate 10: 5.1 per 1 ms tick; bursts of ceil(2 × 5.1).
    assert len(out) == 1 + 11


def test_messages_on_time_are_not_held_back_by_the_depth() -> None:
    clock = FakeClock()
    pb, out, _ = playback([0] * 25, clock)  # 25 messages due at once, on time
    pb.poll(lambda _t, d: out.append((clock.now, d)))
    assert len(out) == 25


def test_while_paused_messages_are_read_ahead_but_not_published() -> None:
    clock = FakeClock(step=1_000)  # 1 µs per clock read
    times = list(range(0, 3000, 5))  # 3 s of log, a message every 5 ms
    pb, out, source = playback(times, clock, start_paused=True)
    for _ in range(20):
        pb.poll(lambda _t, d: out.append((clock.now, d)))
    assert out == []
    # The next message (m0) plus read-ahead until 2 s (READ_AHEAD_NS) of log past it:
    # m5 … m2000, 400 messages; not the whole 3 s.
    assert source.taken == 1 + READ_AHEAD_NS // (5 * MS)
    pb.resume()
    run(pb, clock, out)
    assert [d for _, d in out] == [b"m%d" % t for t in times]


def test_progress_and_summary_say_where_the_playback_is() -> None:
    clock = FakeClock()
    pb, out, _ = playback([0, 500, 1000], clock, rate=2.0)
    pb.poll(lambda _t, d: out.append((clock.now, d)))
    clock.advance(100 * MS)  # 0.2 s of log at rate 2
    assert pb.progress() == "replay    0.200 / 1.000 s  rate 2  playing  1 published, 0 late"
    run(pb, clock, out)
    assert pb.progress().endswith("1.000 / 1.000 s  rate 2  finished  3 published, 0 late")
    assert pb.summary() == ("published 3 messages on 1 topics; 0 (0.00 %) more than 5 ms late, "
                            "worst 0.000 ms")


# -- with the bag reader --------------------------------------------------------------------


def _recording(seconds: float = 3.0) -> bytes:
    """Two topics at 200 and 50 Hz and a recorded /clock, payloads that name themselves."""
    buffer = io.BytesIO()
    with BagWriter(buffer) as bag:
        bag.add_topic("/joint_states", "sensor_msgs/msg/JointState",
                      offered_qos_profiles_yaml(LOOP))
        bag.add_topic("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray",
                      offered_qos_profiles_yaml(LOOP))
        bag.add_topic("/clock", "rosgraph_msgs/msg/Clock", offered_qos_profiles_yaml(LOOP))
        for k in range(int(seconds * 200)):
            t = T0 + k * 5 * MS
            bag.write("/clock", b"c%d" % k, t, t)
            bag.write("/joint_states", b"js%d" % k, t, t)
            if k % 4 == 0:
                bag.write("/diagnostics", b"d%d" % k, t, t)
    return buffer.getvalue()


FULL = _recording()


def replay_reader(reader: BagReader, options: ReplayOptions) -> tuple[Playback, list[BagMessage]]:
    plan = plan_replay(reader.topics, reader.start_time_ns, reader.end_time_ns, options)
    clock = FakeClock()
    pb = Playback(
        lambda start: reader.messages(plan.names, start_ns=start, end_ns=plan.end_ns),
        plan, options, clock,
    )
    out: list[BagMessage] = []
    for _ in range(100_000):
        if pb.poll(lambda topic, data: out.append(
                BagMessage(topic, "", clock.now, clock.now, data))):
            return pb, out
        clock.advance(MS)
    raise AssertionError("playback did not finish")


def test_a_whole_recording_is_replayed_in_log_order_without_its_clock() -> None:
    reader = BagReader(io.BytesIO(FULL))
    pb, out = replay_reader(reader, ReplayOptions(rate=10.0))
    expected = [(m.topic, m.data) for m in reader.messages() if m.topic != "/clock"]
    assert [(m.topic, m.data) for m in out] == expected
    assert pb.stats.per_topic == {"/joint_states": 600, "/diagnostics": 150}


def test_a_window_of_the_recording_is_replayed_exactly() -> None:
    reader = BagReader(io.BytesIO(FULL))
    _, out = replay_reader(reader, ReplayOptions(start_offset=1.0, duration=0.5,
                                                 topics=("/joint_states",)))
    # [1.0, 1.5) s at 5 ms: steps 200 … 299.
    assert [m.data for m in out] == [b"js%d" % k for k in range(200, 300)]


def test_truncated_recordings_replay_what_is_readable() -> None:
    rng = random.Random(560)
    for cut in sorted(rng.sample(range(len(FULL) // 3, len(FULL)), 25)):
        reader = BagReader(io.BytesIO(FULL[:cut]))
        assert reader.truncated
        if reader.message_count == 0:
            with pytest.raises(ReplayError, match="no messages"):
                replay_reader(reader, ReplayOptions(rate=20.0))
            continue
        _, out = replay_reader(reader, ReplayOptions(rate=20.0))
        readable = [(m.topic, m.data) for m in reader.messages() if m.topic != "/clock"]
        assert [(m.topic, m.data) for m in out] == readable
