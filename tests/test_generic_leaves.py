"""The Leaf base class (parameters, declared keys, remaps) and the generic leaves' SUCCESS,
FAILURE and RUNNING paths and their terminate behaviour when preempted, on a bare blackboard."""

from __future__ import annotations

import py_trees
import pytest
from py_trees.common import Status

from mazebt.bt import registry
from mazebt.bt.leaf import Key, Leaf, Param
from mazebt.bt.leaves.generic import (
    BlackboardEquals,
    BlackboardExists,
    CountTicks,
    Fail,
    Running,
    SetBlackboard,
    Succeed,
    WaitTicks,
)


@pytest.fixture(autouse=True)
def blackboard():
    py_trees.blackboard.Blackboard.clear()
    yield py_trees.blackboard.Blackboard
    py_trees.blackboard.Blackboard.clear()


def ticks(leaf: Leaf, n: int) -> list[Status]:
    out = []
    for _ in range(n):
        leaf.tick_once()
        out.append(leaf.status)
    return out


def preempt(leaf: Leaf) -> None:
    """What a parent does to a RUNNING child it abandons."""
    leaf.stop(Status.INVALID)


# -- base class -------------------------------------------------------------------------------


def test_parameters_take_defaults_and_are_converted():
    leaf = WaitTicks()
    assert (leaf.p.ticks, leaf.p.result, leaf.name) == (1, "success", "wait_ticks")
    assert WaitTicks(name="W", ticks=4).p.ticks == 4


def test_parameter_mistakes_raise_clear_errors():
    with pytest.raises(ValueError, match="unknown parameter 'tiks' for leaf 'wait_ticks'.*'ticks'"):
        WaitTicks(tiks=3)
    with pytest.raises(TypeError, match="parameter 'ticks': expected integer, got a string"):
        WaitTicks(ticks="3")
    with pytest.raises(ValueError, match="must be at least 0"):
        WaitTicks(ticks=-2)
    with pytest.raises(ValueError, match="must be one of 'success', 'failure'"):
        WaitTicks(result="maybe")


def test_float_parameters_accept_whole_numbers_but_not_booleans():
    p = Param("speed", float, 0.5, "m/s", minimum=0.0, maximum=1.0)
    assert p.check(1) == 1.0 and isinstance(p.check(1), float)
    with pytest.raises(TypeError):
        p.check(True)
    with pytest.raises(ValueError, match="at most 1.0"):
        p.check(2)
    assert Param("kinds", list, choices=("a", "b")).check(("a",)) == ["a"]
    with pytest.raises(ValueError, match="each item must be one of"):
        Param("kinds", list, choices=("a", "b")).check(["a", "c"])


def test_missing_required_parameter(monkeypatch):
    class Needs(Leaf):
        """Needs a target."""

        TYPE = "needs"
        PARAMS = (Param("target", str, doc="where to go"),)

        def update(self):
            return Status.SUCCESS

    with pytest.raises(ValueError, match="missing required parameter 'target' \\(string: where to go\\)"):
        Needs()
    assert Needs(target="x").p.target == "x"


def test_undeclared_keys_cannot_be_read_or_written():
    leaf = SetBlackboard(value=1)
    with pytest.raises(AttributeError):
        leaf.get("perception")
    reader = BlackboardEquals()
    with pytest.raises(AttributeError):
        reader.set("value", 3)  # declared as READS only


def test_get_returns_the_default_until_written_and_set_writes_under_the_remap(blackboard):
    reader = BlackboardEquals(remap={"value": "door_open"})
    assert reader.get("value", "none") == "none"
    SetBlackboard(value=5, remap={"value": "door_open"}).tick_once()
    assert reader.get("value") == 5
    assert blackboard.get("/door_open") == 5 and not blackboard.exists("/value")


def test_remap_of_an_undeclared_key_is_refused():
    with pytest.raises(ValueError, match="has no key 'valu' to remap"):
        SetBlackboard(remap={"valu": "x"})
    with pytest.raises(ValueError, match="must be a key name"):
        SetBlackboard(remap={"value": "a.b"})


def test_register_refuses_duplicates_and_bad_declarations(monkeypatch):
    monkeypatch.setattr(registry, "_LEAVES", dict(registry._LEAVES))

    class Again(Leaf):
        TYPE = "succeed"

    with pytest.raises(TypeError, match="registered twice"):
        registry.register(Again)

    class BadDefault(Leaf):
        TYPE = "bad_default"
        PARAMS = (Param("n", int, "three"),)

    with pytest.raises(TypeError, match="default of 'n' is invalid"):
        registry.register(BadDefault)

    class BadKey(Leaf):
        TYPE = "bad_key"
        READS = (Key("a.b"),)

    with pytest.raises(TypeError, match="not a valid key name"):
        registry.register(BadKey)

    class NoType(Leaf):
        pass

    with pytest.raises(TypeError, match="TYPE must be a name"):
        registry.register(NoType)


def test_registry_lists_the_generic_leaves():
    types = registry.leaf_types()
    for name in ("succeed", "fail", "running", "wait_ticks", "blackboard_equals", "blackboard_exists",
                 "set_blackboard", "count_ticks"):
        assert types[name].TYPE == name


# -- generic leaves ---------------------------------------------------------------------------


def test_fixed_results():
    assert ticks(Succeed(), 2) == [Status.SUCCESS] * 2
    assert ticks(Fail(), 2) == [Status.FAILURE] * 2
    running = Running()
    assert ticks(running, 3) == [Status.RUNNING] * 3
    preempt(running)
    assert running.status == Status.INVALID


def test_wait_ticks_runs_then_succeeds_or_fails():
    assert ticks(WaitTicks(ticks=2), 4) == [Status.RUNNING, Status.RUNNING, Status.SUCCESS,
                                            Status.RUNNING]  # entered again after finishing
    assert ticks(WaitTicks(ticks=1, result="failure"), 2) == [Status.RUNNING, Status.FAILURE]
    assert ticks(WaitTicks(ticks=0), 1) == [Status.SUCCESS]


def test_wait_ticks_starts_over_after_being_preempted():
    leaf = WaitTicks(ticks=3)
    assert ticks(leaf, 2) == [Status.RUNNING, Status.RUNNING]
    preempt(leaf)
    assert leaf.status == Status.INVALID and leaf.count == 0
    assert ticks(leaf, 4) == [Status.RUNNING] * 3 + [Status.SUCCESS]


def test_blackboard_equals(blackboard):
    leaf = BlackboardEquals(equals="open", remap={"value": "door"})
    assert ticks(leaf, 1) == [Status.FAILURE] and leaf.feedback_message == "not written yet"
    blackboard.set("/door", "closed")
    assert ticks(leaf, 1) == [Status.FAILURE]
    blackboard.set("/door", "open")
    assert ticks(leaf, 1) == [Status.SUCCESS]


def test_blackboard_exists(blackboard):
    leaf = BlackboardExists(remap={"value": "seen"})
    assert ticks(leaf, 1) == [Status.FAILURE]
    blackboard.set("/seen", None)  # written, even if empty
    assert ticks(leaf, 1) == [Status.SUCCESS]


def test_set_blackboard(blackboard):
    assert ticks(SetBlackboard(value=[1, 2]), 1) == [Status.SUCCESS]
    assert blackboard.get("/value") == [1, 2]


def test_count_ticks_counts_until_and_keeps_the_count_when_preempted(blackboard):
    leaf = CountTicks(until=3, remap={"counter": "laps"})
    assert ticks(leaf, 2) == [Status.RUNNING, Status.RUNNING]
    preempt(leaf)
    assert blackboard.get("/laps") == 2  # the count lives on the blackboard, not in the leaf
    assert ticks(leaf, 1) == [Status.SUCCESS]
    forever = CountTicks(remap={"counter": "n"})
    assert ticks(forever, 5) == [Status.RUNNING] * 5 and blackboard.get("/n") == 5


def test_get_and_set_reach_the_remapped_location_and_keep_the_access_rules():
    import py_trees

    from mazebt.bt.leaf import Key, Leaf

    class Probe(Leaf):
        TYPE = "probe_for_access"
        READS = (Key("seen", "read only", "int"),)
        WRITES = (Key("said", "written", "int"),)

        def update(self):
            return py_trees.common.Status.SUCCESS

    py_trees.blackboard.Blackboard.clear()
    leaf = Probe(remap={"seen": "elsewhere", "said": "out"})
    assert leaf.get("seen", 7) == 7                      # not written yet: the default
    py_trees.blackboard.Blackboard.storage["/elsewhere"] = 3
    assert leaf.get("seen") == 3
    leaf.set("said", 5)
    assert py_trees.blackboard.Blackboard.storage["/out"] == 5 and leaf.get("said") == 5
    with pytest.raises(AttributeError):
        leaf.set("seen", 1)                              # read only
    with pytest.raises(AttributeError):
        leaf.get("undeclared")
    py_trees.blackboard.Blackboard.enable_activity_stream()
    try:                                                 # the activity stream still sees it all
        leaf.set("said", 6)
        stream = py_trees.blackboard.Blackboard.activity_stream.data
        assert any(item.key == "/out" for item in stream)
    finally:
        py_trees.blackboard.Blackboard.disable_activity_stream()
