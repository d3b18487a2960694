"""Writing a spec back to YAML: load(write(load(f))) == load(f) for every tree file shipped."""

from __future__ import annotations

import enum
from pathlib import Path

import py_trees
import pytest

from mazebt.bt import registry
from mazebt.bt.leaf import Leaf, Param
from mazebt.bt.loader import CompositeNode, DecoratorNode, LeafNode, SubtreeNode, TreeSpec, load_tree
from mazebt.bt.writer import write_tree

ROOT = Path(__file__).resolve().parents[1]
TREE_FILES = sorted((ROOT / "trees").rglob("*.yaml"))


@pytest.fixture(autouse=True)
def blackboard():
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()


def test_there_are_tree_files_to_round_trip():
    assert len(TREE_FILES) >= 6


@pytest.mark.parametrize("path", TREE_FILES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_tree_file_round_trips(path, tmp_path):
    spec = load_tree(path)
    # Written somewhere else, with include paths rewritten relative to the new place.
    copy = tmp_path / path.name
    copy.write_text(write_tree(spec, base_dir=tmp_path), encoding="utf-8")
    again = load_tree(copy)
    assert again == spec
    # The canonical form is a fixed point.
    assert write_tree(again, base_dir=tmp_path) == write_tree(spec, base_dir=tmp_path)


def test_include_paths_are_kept_as_written_by_default():
    spec = load_tree(ROOT / "trees" / "examples" / "include.yaml")
    assert "include:\n  - library.yaml\n" in write_tree(spec)


def test_a_spec_built_in_python_round_trips(tmp_path):
    spec = TreeSpec(
        description="built in Python",
        tree=CompositeNode(
            kind="parallel", name="P", policy="success_on_selected", selected=("A",), synchronise=False,
            children=(
                DecoratorNode(type="timeout", name="A", args={"duration": 1.5},
                              child=LeafNode(type="wait_ticks", params={"ticks": 2, "result": "failure"})),
                SubtreeNode(subtree="flag", name="B", remap={"x": "door/open"}),
            ),
        ),
        subtrees={"flag": CompositeNode(kind="selector", memory=False, remap={"value": "x"},
                                        children=(LeafNode(type="blackboard_equals",
                                                           params={"equals": [1, "two"]}),))},
    )
    path = tmp_path / "t.yaml"
    path.write_text(write_tree(spec), encoding="utf-8")
    assert load_tree(path) == spec


def test_every_node_option_survives(tmp_path):
    text = """
tree:
  sequence: {name: Main, memory: false}
  remap: {flag: f}
  children:
    - selector: {memory: true}
      children:
        - leaf: set_blackboard
          name: Set
          params: {value: {a: 1, b: [2, 3]}}
          remap: {value: flag}
    - decorator: one_shot
      name: Once
      args: {policy: on_completion}
      child:
        parallel: {policy: success_on_one}
        children:
          - leaf: succeed
"""
    path = tmp_path / "t.yaml"
    path.write_text(text.lstrip(), encoding="utf-8")
    assert write_tree(load_tree(path)) == text.lstrip()


def test_enum_parameters_are_written_by_value(tmp_path, monkeypatch):
    class Side(str, enum.Enum):
        LEFT = "left"
        RIGHT = "right"

    class Pick(Leaf):
        """Test leaf with an enum parameter."""

        TYPE = "pick"
        PARAMS = (Param("side", Side, Side.LEFT, "which side"),)

        def update(self):
            return py_trees.common.Status.SUCCESS

    monkeypatch.setitem(registry._LEAVES, "pick", Pick)
    spec = TreeSpec(tree=LeafNode(type="pick", params={"side": Side.RIGHT}))
    text = write_tree(spec)
    assert "params: {side: right}" in text
    path = tmp_path / "t.yaml"
    path.write_text(text, encoding="utf-8")
    loaded = load_tree(path)
    assert loaded.tree.params == {"side": "right"}
    assert Pick(**loaded.tree.params).p.side is Side.RIGHT


# -- property: any valid spec round trips ------------------------------------------------------

from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

_text = st.text(st.characters(codec="utf-8", exclude_categories=("Cs", "Cc")), min_size=1, max_size=30)
_keys = st.from_regex(r"[a-z_][a-z0-9_]{0,6}(/[a-z_][a-z0-9_]{0,6})?", fullmatch=True)
_scalars = st.one_of(st.booleans(), st.integers(-10**6, 10**6), _text,
                     st.floats(allow_nan=False, allow_infinity=False, width=32), st.none())
_values = st.recursive(_scalars, lambda inner: st.one_of(st.lists(inner, max_size=3),
                                                         st.dictionaries(_keys, inner, max_size=3)), max_leaves=6)


def _leaves():
    return st.one_of(
        st.builds(lambda t: LeafNode(type=t), st.sampled_from(["succeed", "fail", "running"])),
        st.builds(lambda n, r: LeafNode(type="wait_ticks", params={"ticks": n, "result": r}),
                  st.integers(0, 100), st.sampled_from(["success", "failure"])),
        st.builds(lambda v, k: LeafNode(type="set_blackboard", params={"value": v}, remap={"value": k}),
                  _values, _keys),
        st.builds(lambda v: LeafNode(type="blackboard_equals", params={"equals": v}), _values),
    )


def _named(children):
    return tuple(
        type(c)(**{**{f: getattr(c, f) for f in c.__dataclass_fields__ if f != "origin"}, "name": f"n{i}"})
        for i, c in enumerate(children)
    )


def _nodes():
    return st.recursive(
        _leaves(),
        lambda inner: st.one_of(
            st.builds(lambda k, m, cs: CompositeNode(kind=k, memory=m, children=_named(cs)),
                      st.sampled_from(["sequence", "selector"]), st.booleans(),
                      st.lists(inner, min_size=1, max_size=3)),
            st.builds(lambda cs, s: CompositeNode(kind="parallel", policy="success_on_all", synchronise=s,
                                                  children=_named(cs)),
                      st.lists(inner, min_size=1, max_size=3), st.one_of(st.none(), st.booleans())),
            st.builds(lambda c, n: DecoratorNode(type="retry", args={"num_failures": n}, child=c),
                      inner, st.integers(1, 9)),
            st.builds(lambda c, d: DecoratorNode(type="timeout", args={"duration": d}, child=c),
                      inner, st.floats(0, 1e6, allow_nan=False)),
            st.builds(lambda c: DecoratorNode(type="inverter", child=c), inner),
        ),
        max_leaves=8,
    )


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(tree=_nodes(), description=st.one_of(st.none(), _text))
def test_any_valid_spec_round_trips(tree, description, tmp_path):
    spec = TreeSpec(tree=tree, description=description)
    path = tmp_path / "t.yaml"
    path.write_text(write_tree(spec), encoding="utf-8")
    assert load_tree(path) == spec


def test_tree_format_command_prints_the_canonical_form(capsys):
    from mazebt.cli import main

    path = ROOT / "trees" / "examples" / "remapping.yaml"
    assert main(["tree", "format", str(path)]) == 0
    assert capsys.readouterr().out == write_tree(load_tree(path))
