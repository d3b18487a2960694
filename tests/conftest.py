import py_trees
import pytest


@pytest.fixture(autouse=True)
def _clean_blackboard():
    """Every test starts with an empty blackboard (py_trees keeps it process-global)."""
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()
