"""Tree dumps (text, dot, images where graphviz is installed), status tracking, and the leaf
catalogue in docs/ being up to date with the registry."""

from __future__ import annotations

import os
import re
import stat
import textwrap
from pathlib import Path

import py_trees
import pytest
from py_trees.common import Status

from mazebt.bt import catalogue, display
from mazebt.bt.loader import build, load_tree
from mazebt.bt.registry import DECORATORS, leaf_types
from mazebt.cli import main

ROOT = Path(__file__).resolve().parents[1]

TREE = """
tree:
  selector: {name: Top, memory: false}
  children:
    - sequence: {name: 'Say "hi"', memory: true}
      children:
        - leaf: fail
    - decorator: inverter
      name: Not
      child: {leaf: fail, name: Nope}
    - leaf: running
"""


@pytest.fixture(autouse=True)
def blackboard():
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()


@pytest.fixture
def root(tmp_path):
    path = tmp_path / "tree.yaml"
    path.write_text(textwrap.dedent(TREE), encoding="utf-8")
    return build(load_tree(path))


def test_text_shows_structure_types_and_status(root):
    before = display.text(root)
    assert before.splitlines()[0] == "[o] Top (selector) [-]"
    root.tick_once()
    lines = display.text(root).splitlines()
    assert lines == [
        "[o] Top (selector) [o]",
        '    {-} Say "hi" (sequence) [x]',
        "        --> fail [x]",
        "    -^- Not (inverter) [o] -- failure -> success",
        "        --> Nope (fail) [x] <<",  # the tick ended here
        "    --> running [-]",
    ]
    assert display.text(root, status=False, unicode=True).splitlines()[3] == "    -^- Not (inverter)"


def test_text_marks_the_active_leaf(tmp_path):
    path = tmp_path / "t.yaml"
    path.write_text("tree:\n  sequence: {memory: true}\n  children:\n    - leaf: succeed\n"
                    "    - leaf: running\n", encoding="utf-8")
    root = build(load_tree(path))
    root.tick_once()
    lines = display.text(root, unicode=True).splitlines()
    assert lines[1] == "    --> succeed [✓]"
    assert lines[2] == "    --> running [*] <<"


def test_dot_has_one_node_per_behaviour_and_escapes_labels(root):
    root.tick_once()
    text = display.dot(root, title="t")
    nodes = re.findall(r"^  (n\d+) \[label=", text, re.M)
    edges = re.findall(r"^  n\d+ -> n\d+;", text, re.M)
    assert len(nodes) == sum(1 for _ in root.iterate()) == 6
    assert len(edges) == len(nodes) - 1
    assert 'label="Say \\"hi\\"\\nsequence (memory)"' in text
    assert "n3 [label=\"Not\\ninverter\", shape=ellipse, fillcolor=ghostwhite, color=forestgreen" in text
    assert text.startswith("digraph tree {") and text.rstrip().endswith("}")


def test_dumps_without_graphviz_write_text_and_dot_only(root, tmp_path, monkeypatch):
    monkeypatch.setattr(display.shutil, "which", lambda name: None)
    written = display.write_dumps(root, tmp_path / "out")
    assert sorted(written) == ["dot", "txt"]
    assert (tmp_path / "out" / "tree.txt").read_text(encoding="utf-8") == display.text(root, unicode=True)
    assert (tmp_path / "out" / "tree.dot").read_text(encoding="utf-8") == display.dot(root)


def test_dumps_with_graphviz_write_images(root, tmp_path, monkeypatch):
    # A stand-in for graphviz's `dot`: copies its input to the -o file.
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    fake = bin_dir / "dot"
    fake.write_text('#!/bin/sh\nout=""\nwhile [ $# -gt 0 ]; do\n  if [ "$1" = "-o" ]; then out="$2"; shift; fi\n'
                    '  shift\ndone\ncat > "$out"\n')
    fake.chmod(fake.stat().st_mode | stat.S_IEXEC)
    monkeypatch.setenv("PATH", f"{bin_dir}{os.pathsep}{os.environ.get('PATH', '')}")
    assert display.graphviz_available()
    written = display.write_dumps(root, tmp_path / "out", stem="snap")
    assert sorted(written) == ["dot", "png", "svg", "txt"]
    assert (tmp_path / "out" / "snap.svg").read_text() == display.dot(root)


def test_tree_render_command(tmp_path, capsys):
    example = ROOT / "trees" / "examples" / "parallel.yaml"
    assert main(["tree", "render", str(example), "-o", str(tmp_path)]) == 0
    assert (tmp_path / "tree.txt").read_text(encoding="utf-8").startswith("/_/ WorkWithWatchdog (parallel)\n")
    assert "digraph tree" in (tmp_path / "tree.dot").read_text(encoding="utf-8")
    out = capsys.readouterr().out
    assert "tree.txt" in out and "tree.dot" in out
    assert main(["tree", "render", str(example)]) == 0
    assert "--> Worker (wait_ticks)" in capsys.readouterr().out


def test_status_tracker_reports_changes_and_the_active_leaf(root):
    tracker = display.StatusTracker(root)
    assert tracker.changes() == [] and tracker.active() is None
    root.tick_once()
    changes = dict((path, (old, new)) for path, old, new in tracker.changes())
    assert changes["Top"] == (Status.INVALID, Status.SUCCESS)
    assert changes['Top/Say "hi"/fail'] == (Status.INVALID, Status.FAILURE)
    assert "Top/running" not in changes
    assert tracker.changes() == []  # nothing new without a tick
    assert tracker.active() == "Top/Not/Nope"
    assert tracker.text() == display.text(root)
    assert tracker.text(status=False, unicode=True) == display.text(root, status=False)


def test_leaf_catalogue_in_docs_is_up_to_date():
    path = ROOT / "docs" / "leaves.md"
    assert path.exists(), "run: python -m mazebt.bt.catalogue"
    assert path.read_text(encoding="utf-8") == catalogue.generate(), \
        "docs/leaves.md is stale: run python -m mazebt.bt.catalogue"


def test_catalogue_documents_every_leaf_parameter_and_key():
    text = catalogue.generate()
    for name, cls in leaf_types().items():
        assert f"### `{name}`" in text
        for p in cls.PARAMS:
            assert f"| `{p.name}` |" in text
        for k in cls.READS + cls.WRITES:
            assert f"- `{k.name}`" in text
    for name in DECORATORS:
        assert f"### `{name}`" in text
    assert "| `ticks` | integer | `1` | ≥ 0 | number of ticks to stay RUNNING |" in text


def test_tree_leaves_command_prints_the_catalogue(capsys):
    assert main(["tree", "leaves"]) == 0
    assert capsys.readouterr().out == catalogue.generate()


@pytest.mark.filterwarnings("ignore::DeprecationWarning")  # pydot's use of old pyparsing names
def test_dot_text_parses_as_graphviz(root):
    pydot = pytest.importorskip("pydot")  # its parser checks the syntax without graphviz installed
    root.tick_once()
    (graph,) = pydot.graph_from_dot_data(display.dot(root, title='a "quoted" title'))
    names = [n.get_name() for n in graph.get_nodes() if n.get_name() not in ("graph", "node", "edge")]
    assert names == [f"n{i}" for i in range(6)]
    assert len(graph.get_edges()) == 5
