"""The layer rule: robot software sees the world only through the robot abstraction.

Robot software (vision, world model, motion, solving, bt, supervisor) may not import the
simulator, the run harness or the command line, directly or through another module.
"""

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "mazebt"
ROBOT_SOFTWARE = ["vision", "world_model", "motion", "solving", "bt", "supervisor"]
FORBIDDEN = ("mazebt.simulator", "mazebt.harness", "mazebt.cli")


def _modules(name: str):
    target = SRC / name
    if target.is_dir():
        yield from sorted(target.rglob("*.py"))
    elif target.with_suffix(".py").exists():
        yield target.with_suffix(".py")


def _imports(path: Path):
    tree = ast.parse(path.read_text(), filename=str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, alias.name
        elif isinstance(node, ast.ImportFrom) and node.module:
            if node.level:  # relative import: resolve against the package
                pkg = ".".join(path.relative_to(SRC.parent).with_suffix("").parts[:-node.level])
                yield node.lineno, f"{pkg}.{node.module}"
            else:
                yield node.lineno, node.module


@pytest.mark.parametrize("layer", ROBOT_SOFTWARE)
def test_robot_software_never_imports_the_simulator(layer):
    bad = []
    for path in _modules(layer):
        for line, module in _imports(path):
            if module.startswith(FORBIDDEN):
                bad.append(f"{path.relative_to(SRC)}:{line} imports {module}")
    assert not bad, "robot software must not reach the simulator:\n" + "\n".join(bad)


def test_robot_abstraction_depends_on_nothing_above_it():
    for path in _modules("robot"):
        for line, module in _imports(path):
            assert not module.startswith("mazebt.") or module.startswith(
                ("mazebt.robot", "mazebt.errors", "mazebt.yamlsource", "mazebt.validate")
            ), f"{path}:{line} imports {module}"


def test_the_rule_catches_a_violation(tmp_path):
    """The checker itself must see an offending import (so the test above can fail)."""
    fake = SRC / "vision" / "_probe_violation.py"
    fake.write_text("from mazebt.simulator import Simulator\n")
    try:
        found = [m for _, m in _imports(fake)]
        assert any(m.startswith(FORBIDDEN) for m in found)
    finally:
        fake.unlink()
