"""The YAML source loader: data and line numbers, whichever parser PyYAML has."""

from pathlib import Path

import pytest
import yaml

from mazebt import yamlsource
from mazebt.errors import UserError

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = sorted(p for d in ("src", "trees", "sim") for p in (ROOT / d).rglob("*.yaml"))


def test_lines_follow_keys_and_items():
    data, source = yamlsource.loads("a: 1\nb:\n  - x\n  - {c: 2}\n", "f.yaml")
    assert data == {"a": 1, "b": ["x", {"c": 2}]}
    assert source.line(("b", 1, "c")) == 4 and source.line(("a",)) == 1
    assert source.line(("b", 7)) == 3          # a missing item falls back to its list


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: str(p.relative_to(ROOT)))
def test_libyaml_and_pure_python_agree(path, monkeypatch):
    text = path.read_text()
    fast = yamlsource.loads(text, str(path))
    monkeypatch.setattr(yamlsource, "_Loader", yaml.SafeLoader)
    slow = yamlsource.loads(text, str(path))
    assert fast[0] == slow[0] and fast[1].lines == slow[1].lines


@pytest.mark.parametrize("loader", [yaml.SafeLoader, getattr(yaml, "CSafeLoader", yaml.SafeLoader)])
def test_malformed_yaml_names_its_line(loader, monkeypatch):
    monkeypatch.setattr(yamlsource, "_Loader", loader)
    with pytest.raises(UserError, match=r"f\.yaml:2: malformed YAML"):
        yamlsource.loads("a: [1, 2\nb: 3", "f.yaml")
