"""Tree files: every class of mistake is a clear error with file, line and node path; correct
files build the py_trees tree they describe (composites, decorators with their arguments,
subtrees, includes, remaps)."""

from __future__ import annotations

import textwrap
from pathlib import Path

import py_trees
import pytest
from py_trees.common import Status

from mazebt.bt import registry
from mazebt.bt.leaf import Leaf, Param
from mazebt.bt.loader import CompositeNode, LeafNode, TreeSpec, build, load_tree
from mazebt.cli import main
from mazebt.errors import UserError


@pytest.fixture(autouse=True)
def blackboard():
    py_trees.blackboard.Blackboard.clear()
    yield py_trees.blackboard.Blackboard
    py_trees.blackboard.Blackboard.clear()


def write(tmp_path: Path, text: str, name: str = "tree.yaml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text).lstrip("\n"), encoding="utf-8")
    return path


def check(path: Path, capsys) -> tuple[int, list[str]]:
    """Run `mazebt tree check` and return its exit code and error lines."""
    code = main(["tree", "check", str(path)])
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return code, [line for line in err.splitlines() if line.strip()]


def one_error(path: Path, capsys) -> str:
    code, lines = check(path, capsys)
    assert code == 2
    assert len(lines) == 1, lines
    return lines[0]


OK_HEAD = """
tree:
  sequence: {name: Main, memory: true}
  children:
"""


# -- correct files ----------------------------------------------------------------------------


def test_a_correct_file_checks_with_exit_0(tmp_path, capsys):
    path = write(tmp_path, OK_HEAD + "    - leaf: succeed\n    - leaf: wait_ticks\n      params: {ticks: 2}\n")
    assert main(["tree", "check", str(path)]) == 0
    assert "ok (3 nodes" in capsys.readouterr().out


def test_every_shipped_tree_checks(capsys):
    files = sorted((Path(__file__).resolve().parents[1] / "trees").rglob("*.yaml"))
    assert files, "no tree files found"
    assert main(["tree", "check", *map(str, files)]) == 0, capsys.readouterr().err


def test_spec_is_plain_and_comparable(tmp_path):
    path = write(tmp_path, OK_HEAD + "    - leaf: wait_ticks\n      params: {ticks: 2}\n")
    spec = load_tree(path)
    assert spec == TreeSpec(
        tree=CompositeNode(kind="sequence", name="Main", memory=True,
                           children=(LeafNode(type="wait_ticks", params={"ticks": 2}),)),
    )
    assert spec.tree.children[0].origin.line == 4
    assert spec.tree.children[0].origin.path == ("tree", "children", 0)


# -- validation: one test per class of mistake ------------------------------------------------


def test_malformed_yaml_reports_its_line(tmp_path, capsys):
    path = write(tmp_path, "tree:\n  sequence: {memory: true\n  children: []\n")
    message = one_error(path, capsys)
    assert f"{path}:" in message and "malformed YAML" in message


def test_missing_file_and_empty_file(tmp_path, capsys):
    assert "no such file" in one_error(tmp_path / "nope.yaml", capsys)
    assert "the file is empty" in one_error(write(tmp_path, "\n"), capsys)


def test_unknown_top_level_key_suggests_the_right_one(tmp_path, capsys):
    path = write(tmp_path, OK_HEAD + "    - leaf: succeed\nsubtree: {}\n")
    message = one_error(path, capsys)
    assert f"{path}:5: subtree: unknown key 'subtree'" in message
    assert "did you mean 'subtrees'" in message


def test_node_without_kind_suggests_the_misspelt_kind(tmp_path, capsys):
    path = write(tmp_path, OK_HEAD + "    - sequnce: {memory: true}\n      children: [{leaf: succeed}]\n")
    message = one_error(path, capsys)
    assert f"{path}:4: tree.children[0]: a node needs one of" in message
    assert "did you mean 'sequence'" in message


def test_a_key_written_twice_is_reported(tmp_path, capsys):
    path = write(tmp_path, OK_HEAD + "    - leaf: wait_ticks\n      params: {ticks: 2}\n      params: {ticks: 3}\n")
    message = one_error(path, capsys)
    assert f"{path}:6: tree.children[0].params: key 'params' is written twice (also line 5)" in message


def test_include_must_be_a_list(tmp_path, capsys):
    path = write(tmp_path, "include: lib.yaml\ntree: {leaf: succeed}\n")
    assert "include: expected a list of files, e.g. 'include: [lib.yaml]'" in one_error(path, capsys)


def test_node_with_two_kinds(tmp_path, capsys):
    path = write(tmp_path, OK_HEAD + "    - leaf: succeed\n      subtree: x\n")
    assert "tree.children[0]: a node has exactly one of" in one_error(path, capsys)


def test_node_that_is_not_a_mapping(tmp_path, capsys):
    path = write(tmp_path, OK_HEAD + "    - succeed\n")
    message = one_error(path, capsys)
    assert f"{path}:4: tree.children[0]: expected a node" in message and "'succeed'" in message


def test_unknown_key_in_a_node(tmp_path, capsys):
    path = write(tmp_path, OK_HEAD + "    - leaf: wait_ticks\n      param: {ticks: 2}\n")
    message = one_error(path, capsys)
    assert f"{path}:5: tree.children[0].param: unknown key 'param'" in message
    assert "did you mean 'params'" in message


def test_unknown_leaf_type_suggests_closest(tmp_path, capsys):
    path = write(tmp_path, OK_HEAD + "    - leaf: succeed\n    - leaf: wait_tick\n")
    message = one_error(path, capsys)
    assert f"{path}:5: tree.children[1].leaf: unknown leaf type 'wait_tick'" in message
    assert "did you mean 'wait_ticks'" in message


def test_unknown_parameter_suggests_closest(tmp_path, capsys):
    path = write(tmp_path, OK_HEAD + "    - leaf: wait_ticks\n      params: {tiks: 2}\n")
    message = one_error(path, capsys)
    assert f"{path}:5: tree.children[0].params.tiks: unknown parameter 'tiks'" in message
    assert "did you mean 'ticks'" in message


def test_wrong_parameter_type(tmp_path, capsys):
    path = write(tmp_path, OK_HEAD + "    - leaf: wait_ticks\n      params:\n        ticks: three\n")
    message = one_error(path, capsys)
    assert f"{path}:6: tree.children[0].params.ticks: parameter 'ticks': expected integer" in message


def test_parameter_out_of_range_and_not_a_choice(tmp_path, capsys):
    path = write(tmp_path, OK_HEAD + "    - leaf: wait_ticks\n      params: {ticks: -1, result: maybe}\n")
    code, lines = check(path, capsys)
    assert code == 2 and len(lines) == 2
    assert any("params.ticks: parameter 'ticks': must be at least 0" in l for l in lines)
    assert any("params.result: parameter 'result': must be one of 'success', 'failure'" in l for l in lines)


def test_missing_required_argument(tmp_path, capsys):
    path = write(tmp_path, OK_HEAD + "    - decorator: retry\n      child: {leaf: fail}\n")
    message = one_error(path, capsys)
    assert f"{path}:4: tree.children[0].args: missing required parameter 'num_failures'" in message


def test_unknown_decorator_suggests_closest(tmp_path, capsys):
    path = write(tmp_path, OK_HEAD + "    - decorator: invertor\n      child: {leaf: fail}\n")
    message = one_error(path, capsys)
    assert f"{path}:4: tree.children[0].decorator: unknown decorator 'invertor'" in message
    assert "did you mean 'inverter'" in message


def test_decorator_child_must_be_one_node(tmp_path, capsys):
    path = write(tmp_path, OK_HEAD + "    - decorator: inverter\n      child: [{leaf: fail}]\n")
    assert "tree.children[0].child: a decorator has one child" in one_error(path, capsys)
    path = write(tmp_path, OK_HEAD + "    - decorator: inverter\n")
    assert "tree.children[0]: a decorator needs 'child:'" in one_error(path, capsys)


def test_sequence_needs_explicit_memory(tmp_path, capsys):
    path = write(tmp_path, "tree:\n  sequence: {name: Main}\n  children: [{leaf: succeed}]\n")
    message = one_error(path, capsys)
    assert f"{path}:2: tree.sequence: a sequence needs 'memory: true'" in message
    path = write(tmp_path, "tree:\n  selector: {memory: yes please}\n  children: [{leaf: succeed}]\n")
    assert "tree.selector.memory: expected true or false" in one_error(path, capsys)


def test_composite_needs_children(tmp_path, capsys):
    path = write(tmp_path, "tree:\n  sequence: {memory: true}\n  children: []\n")
    assert "tree.children: expected a non-empty list of nodes" in one_error(path, capsys)


def test_parallel_policy_and_selection(tmp_path, capsys):
    path = write(tmp_path, "tree:\n  parallel: {policy: success_on_none}\n  children: [{leaf: succeed}]\n")
    message = one_error(path, capsys)
    assert "tree.parallel.policy: unknown policy 'success_on_none'" in message
    assert "did you mean" in message
    path = write(tmp_path, """
        tree:
          parallel: {policy: success_on_selected, selected: [Worker]}
          children:
            - leaf: succeed
              name: Worke
            - leaf: running
        """)
    message = one_error(path, capsys)
    assert "tree.parallel.selected: 'selected' names 'Worker', which is not a child" in message
    assert "did you mean 'Worke'" in message
    path = write(tmp_path, "tree:\n  parallel: {policy: success_on_selected}\n  children: [{leaf: succeed}]\n")
    assert "needs 'selected: [child names]'" in one_error(path, capsys)
    path = write(tmp_path, "tree:\n  parallel: {policy: success_on_one, synchronise: true}\n"
                           "  children: [{leaf: succeed}]\n")
    assert "tree.parallel.synchronise: 'synchronise' applies to" in one_error(path, capsys)


def test_duplicate_sibling_names(tmp_path, capsys):
    path = write(tmp_path, OK_HEAD + "    - leaf: succeed\n    - leaf: succeed\n")
    message = one_error(path, capsys)
    assert f"{path}:5: tree.children[1]: two children of this sequence are named 'succeed'" in message
    assert "also children[0]" in message


def test_remap_of_an_undeclared_key(tmp_path, capsys):
    path = write(tmp_path, OK_HEAD + "    - leaf: set_blackboard\n      remap: {valeu: door_open}\n")
    message = one_error(path, capsys)
    assert f"{path}:5: tree.children[0].remap.valeu: leaf 'set_blackboard' has no key 'valeu'" in message
    assert "did you mean 'value'" in message


def test_remap_target_must_be_a_key_name(tmp_path, capsys):
    path = write(tmp_path, OK_HEAD + "    - leaf: set_blackboard\n      remap: {value: door open}\n")
    assert "tree.children[0].remap.value: remap 'value: door open'" in one_error(path, capsys)


def test_remap_on_a_branch_must_match_a_key_below(tmp_path, capsys):
    path = write(tmp_path, """
        tree:
          sequence: {memory: true}
          remap: {countr: laps}
          children:
            - leaf: count_ticks
        """)
    message = one_error(path, capsys)
    assert f"{path}:3: tree.remap.countr: remaps 'countr', but no leaf below this node uses" in message
    assert "did you mean 'counter'" in message


def test_unknown_subtree_suggests_closest(tmp_path, capsys):
    path = write(tmp_path, """
        tree:
          subtree: handle_dor
        subtrees:
          handle_door: {leaf: succeed}
        """)
    message = one_error(path, capsys)
    assert f"{path}:2: tree.subtree: unknown subtree 'handle_dor'" in message
    assert "did you mean 'handle_door'" in message


def test_recursive_subtrees_are_a_cycle(tmp_path, capsys):
    path = write(tmp_path, """
        tree: {subtree: a}
        subtrees:
          a:
            sequence: {memory: true}
            children: [{subtree: b}]
          b:
            selector: {memory: false}
            children:
              - leaf: succeed
              - subtree: a
        """)
    message = one_error(path, capsys)
    assert "contains itself: a -> b -> a" in message
    assert f"{path}:10: subtrees.b.children[1].subtree:" in message


def test_include_cycle(tmp_path, capsys):
    write(tmp_path, "include: [b.yaml]\nsubtrees:\n  x: {leaf: succeed}\n", "a.yaml")
    write(tmp_path, "include: [a.yaml]\nsubtrees:\n  y: {leaf: succeed}\n", "b.yaml")
    main_file = write(tmp_path, "include: [a.yaml]\ntree: {subtree: x}\n")
    message = one_error(main_file, capsys)
    assert f"{tmp_path / 'b.yaml'}:1: include[0]: include cycle: a.yaml -> b.yaml -> a.yaml" in message


def test_include_of_a_missing_file(tmp_path, capsys):
    path = write(tmp_path, "include: [lib/none.yaml]\ntree: {leaf: succeed}\n")
    message = one_error(path, capsys)
    assert f"{path}:1: include[0]: cannot include 'lib/none.yaml': no such file" in message


def test_problems_inside_an_included_file_name_that_file(tmp_path, capsys):
    lib = write(tmp_path, "subtrees:\n  x:\n    leaf: succed\n", "lib.yaml")
    path = write(tmp_path, "include: [lib.yaml]\ntree: {subtree: x}\n")
    message = one_error(path, capsys)
    assert message.startswith(f"mazebt: {lib}:3: subtrees.x.leaf: unknown leaf type 'succed'")


def test_duplicate_subtree_name_across_includes(tmp_path, capsys):
    lib = write(tmp_path, "subtrees:\n  x: {leaf: succeed}\n", "lib.yaml")
    path = write(tmp_path, "include: [lib.yaml]\ntree: {subtree: x}\nsubtrees:\n  x: {leaf: fail}\n")
    message = one_error(path, capsys)
    assert f"{path}:4: subtrees.x: subtree 'x' is defined twice: here and at {lib}:2" in message


def test_diamond_includes_are_not_duplicates(tmp_path, capsys):
    write(tmp_path, "subtrees:\n  x: {leaf: succeed}\n", "base.yaml")
    write(tmp_path, "include: [base.yaml]\nsubtrees:\n  y: {subtree: x}\n", "left.yaml")
    write(tmp_path, "include: [base.yaml]\nsubtrees:\n  z: {subtree: x}\n", "right.yaml")
    path = write(tmp_path, """
        include: [left.yaml, right.yaml]
        tree:
          sequence: {memory: true}
          children: [{subtree: y}, {subtree: z}]
        """)
    assert main(["tree", "check", str(path)]) == 0, capsys.readouterr().err


def test_all_problems_are_collected_in_one_run(tmp_path, capsys):
    path = write(tmp_path, """
        tree:
          sequence: {memory: true}
          children:
            - leaf: wait_tick
            - leaf: wait_ticks
              params: {ticks: x}
            - decorator: retry
              child: {leaf: fail}
            - subtree: nowhere
        """)
    code, lines = check(path, capsys)
    assert code == 2
    assert len(lines) == 3  # unknown subtrees are checked once the nodes themselves are right
    assert [l.split(": ")[2] for l in lines] == ["tree.children[0].leaf", "tree.children[1].params.ticks",
                                                 "tree.children[2].args"]


def test_a_library_file_checks_but_does_not_build(tmp_path, capsys):
    path = write(tmp_path, "subtrees:\n  x: {leaf: succeed}\n")
    assert main(["tree", "check", str(path)]) == 0
    assert "library" in capsys.readouterr().out
    with pytest.raises(UserError, match="defines subtrees only"):
        build(load_tree(path))


def test_a_leaf_refusing_its_parameters_at_build_is_a_user_error(tmp_path, capsys, monkeypatch):
    class Picky(Leaf):
        """Refuses odd numbers in its own constructor."""

        TYPE = "picky"
        PARAMS = (Param("n", int, 0, "an even number"),)

        def __init__(self, name=None, remap=None, **params):
            super().__init__(name, remap, **params)
            if self.p.n % 2:
                raise ValueError("parameter 'n' must be even")

        def update(self):
            return Status.SUCCESS

    monkeypatch.setitem(registry._LEAVES, "picky", Picky)
    path = write(tmp_path, OK_HEAD + "    - leaf: picky\n      params: {n: 3}\n")
    message = one_error(path, capsys)
    assert f"{path}:4: tree.children[0]: cannot build this node: parameter 'n' must be even" in message


# -- building ---------------------------------------------------------------------------------


def built(tmp_path: Path, text: str, **kwargs) -> py_trees.behaviour.Behaviour:
    return build(load_tree(write(tmp_path, text)), **kwargs)


def tick_until_done(root, limit: int = 50) -> int:
    for n in range(1, limit + 1):
        root.tick_once()
        if root.status != Status.RUNNING:
            return n
    raise AssertionError(f"still RUNNING after {limit} ticks")


def test_composites_are_built_with_memory_and_policy(tmp_path):
    root = built(tmp_path, """
        tree:
          selector: {name: Top, memory: false}
          children:
            - sequence: {name: S, memory: true}
              children: [{leaf: fail}]
            - parallel: {name: P, policy: success_on_selected, selected: [B], synchronise: false}
              children:
                - {leaf: running, name: A}
                - {leaf: succeed, name: B}
        """)
    assert isinstance(root, py_trees.composites.Selector) and root.memory is False
    seq, par = root.children
    assert isinstance(seq, py_trees.composites.Sequence) and seq.memory is True
    assert isinstance(par.policy, py_trees.common.ParallelPolicy.SuccessOnSelected)
    assert par.policy.children == [par.children[1]] and par.policy.synchronise is False
    root.tick_once()
    assert root.status == Status.SUCCESS and par.status == Status.SUCCESS


def test_decorators_are_built_with_their_arguments(tmp_path):
    root = built(tmp_path, """
        tree:
          sequence: {memory: true}
          children:
            - decorator: retry
              args: {num_failures: 3}
              child: {leaf: succeed}
            - decorator: repeat
              args: {num_success: 2}
              child: {leaf: succeed}
            - decorator: one_shot
              args: {policy: on_completion}
              child: {leaf: succeed}
            - decorator: condition
              args: {status: failure}
              child: {leaf: fail}
            - decorator: timeout
              args: {duration: 2.5}
              child: {leaf: succeed}
            - decorator: status_to_blackboard
              args: {key: result}
              child: {leaf: succeed}
            - decorator: eternal_guard
              args: {key: go, equals: 1}
              child: {leaf: succeed}
        """)
    retry, repeat, oneshot, cond, timeout, s2b, guard = root.children
    assert isinstance(retry, py_trees.decorators.Retry) and retry.num_failures == 3
    assert isinstance(repeat, py_trees.decorators.Repeat) and repeat.num_success == 2
    assert oneshot.policy == py_trees.common.OneShotPolicy.ON_COMPLETION
    assert isinstance(cond, py_trees.decorators.Condition) and cond.succeed_status == Status.FAILURE
    assert isinstance(timeout, py_trees.decorators.Timeout) and timeout.duration == 2.5
    assert isinstance(s2b, py_trees.decorators.StatusToBlackboard) and s2b.variable_name == "/result"
    assert isinstance(guard, py_trees.decorators.EternalGuard)


def test_timeout_runs_on_the_trees_clock(tmp_path):
    now = [0.0]
    root = built(tmp_path, """
        tree:
          decorator: timeout
          args: {duration: 5}
          child: {leaf: running}
        """, clock=lambda: now[0])
    root.tick_once()
    now[0] = 4.9
    root.tick_once()
    assert root.status == Status.RUNNING
    now[0] = 5.1
    root.tick_once()
    assert root.status == Status.FAILURE and root.feedback_message == "timed out"
    assert root.children[0].status == Status.INVALID


def test_eternal_guard_stops_the_child_when_the_key_changes(tmp_path, blackboard):
    root = built(tmp_path, """
        tree:
          decorator: eternal_guard
          args: {key: go}
          child: {leaf: running}
        """)
    root.tick_once()
    assert root.status == Status.FAILURE  # key not written yet
    blackboard.set("/go", True)
    root.tick_once()
    assert root.status == Status.RUNNING
    blackboard.set("/go", False)
    root.tick_once()
    assert root.status == Status.FAILURE and root.children[0].status == Status.INVALID


def test_leaf_writes_under_its_remapped_key(tmp_path, blackboard):
    root = built(tmp_path, """
        tree:
          leaf: set_blackboard
          params: {value: 7}
          remap: {value: door_open}
        """)
    root.tick_once()
    assert blackboard.get("/door_open") == 7
    assert not blackboard.exists("/value")


def test_remaps_compose_from_the_leaf_outwards_through_subtrees(tmp_path, blackboard):
    root = built(tmp_path, """
        tree:
          sequence: {memory: true}
          remap: {flag: outer_flag}
          children:
            - subtree: raise
              name: RaiseA
              remap: {target: flag}
            - subtree: raise
              name: RaiseB
        subtrees:
          raise:
            leaf: set_blackboard
            params: {value: yes}
            remap: {value: target}
        """)
    root.tick_once()
    assert root.status == Status.SUCCESS
    assert blackboard.get("/outer_flag") is True  # value -> target -> flag -> outer_flag
    assert blackboard.get("/target") is True  # the second use is not remapped past the subtree
    assert [c.name for c in root.children] == ["RaiseA", "RaiseB"]


def test_status_to_blackboard_key_is_remapped_too(tmp_path, blackboard):
    root = built(tmp_path, """
        tree:
          sequence: {memory: true}
          remap: {result: last_result}
          children:
            - decorator: status_to_blackboard
              args: {key: result}
              child: {leaf: succeed}
        """)
    root.tick_once()
    assert blackboard.get("/last_result") == Status.SUCCESS


def test_included_subtrees_build_and_run(tmp_path, blackboard):
    (tmp_path / "lib").mkdir()
    write(tmp_path, "subtrees:\n  raise: {leaf: set_blackboard, remap: {value: flag}}\n", "lib/common.yaml")
    root = built(tmp_path, """
        include: [lib/common.yaml]
        tree:
          sequence: {memory: true}
          children:
            - subtree: raise
            - {leaf: blackboard_equals, remap: {value: flag}}
        """)
    assert tick_until_done(root) == 1 and root.status == Status.SUCCESS
    assert blackboard.get("/flag") is True


def test_built_nodes_point_back_into_the_file(tmp_path):
    path = write(tmp_path, OK_HEAD + "    - leaf: succeed\n")
    root = build(load_tree(path))
    origin = root.children[0].spec_origin
    assert (origin.source, origin.line, origin.path) == (str(path), 4, ("tree", "children", 0))


EXPECTED = {
    "decorators.yaml": (Status.SUCCESS, {"/report": Status.SUCCESS}),
    "include.yaml": (Status.SUCCESS, {"/flag": True}),
    "parallel.yaml": (Status.SUCCESS, {"/watchdog_ticks": 4}),
    "priorities.yaml": (Status.SUCCESS, {"/work_ticks": 3, "/alarm_ticks": 2, "/alarm": True}),
    "remapping.yaml": (Status.SUCCESS, {"/laps": 2, "/steps": 3}),
    "subtree_reuse.yaml": (Status.SUCCESS, {"/started": True, "/done": True}),
}


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_example_trees_do_what_their_description_says(name, blackboard):
    path = Path(__file__).resolve().parents[1] / "trees" / "examples" / name
    root = build(load_tree(path), clock=lambda: 0.0)
    tick_until_done(root)
    status, values = EXPECTED[name]
    assert root.status == status
    assert {k: blackboard.get(k) for k in values} == values


def test_priority_selector_preempts_the_lower_branch(blackboard):
    root = build(load_tree(Path(__file__).resolve().parents[1] / "trees" / "examples" / "priorities.yaml"))
    priorities = root.children[1]
    work = priorities.children[1]
    for _ in range(3):
        root.tick_once()
    assert work.status == Status.RUNNING
    root.tick_once()  # the alarm is raised this tick: OnAlarm takes over
    assert priorities.children[0].status == Status.RUNNING and work.status == Status.INVALID
