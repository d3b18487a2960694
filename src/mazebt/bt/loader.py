"""Tree files (YAML) -> a validated :class:`TreeSpec` -> a py_trees tree.

Loading is split in two so that nothing runs before the whole tree is known to be right:

1. :func:`load_tree` reads a file and everything it includes, checks it against the registry
   (leaf types, parameters, keys, decorators) and returns a plain, comparable :class:`TreeSpec`.
   Every problem found, in every file, is collected and raised as one
   :class:`~mazebt.errors.UserError`: file, line, the node's path (``tree.children[2].child``),
   what is wrong, and for an unknown name the closest known ones.
2. :func:`build` turns a spec into py_trees behaviours, resolving subtrees and key remaps.

The format is documented in ``docs/trees.md``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Union

import py_trees
import yaml

from mazebt.bt.leaf import KEY_PATTERN, Leaf, absolute_key, param_problems
from mazebt.bt.registry import DECORATORS, BuildContext, leaf_types
from mazebt.errors import Problem, UserError, closest
from mazebt.validate import Checker, describe
from mazebt.yamlsource import KeyPath, Source, format_path
from mazebt.yamlsource import load as load_yaml

COMPOSITES = ("sequence", "selector", "parallel")
KINDS = ("leaf", "decorator", "subtree") + COMPOSITES
POLICIES = ("success_on_all", "success_on_one", "success_on_selected")
TOP_KEYS = ("description", "include", "tree", "subtrees")
_NODE_KEYS = {
    "leaf": ("leaf", "name", "params", "remap"),
    "decorator": ("decorator", "name", "args", "child", "remap"),
    "subtree": ("subtree", "name", "remap"),
    "sequence": ("sequence", "name", "children", "remap"),
    "selector": ("selector", "name", "children", "remap"),
    "parallel": ("parallel", "name", "children", "remap"),
}
_OPTIONS = {
    "sequence": ("name", "memory"),
    "selector": ("name", "memory"),
    "parallel": ("name", "policy", "synchronise", "selected"),
}


# -- the spec ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Origin:
    """Where a node was written: file, key path, line. Not part of a spec's equality."""

    source: str
    path: KeyPath
    line: int | None
    lines: Source | None = field(default=None, compare=False, repr=False)

    def problem(self, message: str, subpath: KeyPath = ()) -> Problem:
        """A problem at this node, or at a key inside it (with that key's line when known)."""
        path = self.path + tuple(subpath)
        line = self.lines.line(path) if self.lines is not None else self.line
        return Problem(self.source, format_path(path), message, line)

    def __str__(self) -> str:
        return f"{self.source}:{self.line}" if self.line else self.source


_NOWHERE = Origin("<python>", (), None)


@dataclass(frozen=True)
class LeafNode:
    """``leaf: TYPE`` with its parameters (as written) and key remaps."""

    type: str
    name: str | None = None
    params: dict[str, Any] = field(default_factory=dict)
    remap: dict[str, str] = field(default_factory=dict)
    origin: Origin = field(default=_NOWHERE, compare=False, repr=False)


@dataclass(frozen=True)
class CompositeNode:
    """``sequence``, ``selector`` or ``parallel`` with its options and children.

    ``memory`` is set for sequence and selector only; ``policy``, ``synchronise`` and
    ``selected`` for parallel only (None where not written).
    """

    kind: str
    children: tuple["Node", ...]
    name: str | None = None
    memory: bool | None = None
    policy: str | None = None
    synchronise: bool | None = None
    selected: tuple[str, ...] | None = None
    remap: dict[str, str] = field(default_factory=dict)
    origin: Origin = field(default=_NOWHERE, compare=False, repr=False)


@dataclass(frozen=True)
class DecoratorNode:
    """``decorator: TYPE`` with its arguments (as written) and its one child."""

    type: str
    child: "Node"
    name: str | None = None
    args: dict[str, Any] = field(default_factory=dict)
    remap: dict[str, str] = field(default_factory=dict)
    origin: Origin = field(default=_NOWHERE, compare=False, repr=False)


@dataclass(frozen=True)
class SubtreeNode:
    """``subtree: NAME``: an instance of a subtree defined in this file or an included one."""

    subtree: str
    name: str | None = None
    remap: dict[str, str] = field(default_factory=dict)
    origin: Origin = field(default=_NOWHERE, compare=False, repr=False)


Node = Union[LeafNode, CompositeNode, DecoratorNode, SubtreeNode]


@dataclass(frozen=True)
class Include:
    """One ``include`` entry: the path as written and the included file's spec."""

    path: str = field(compare=False)
    spec: "TreeSpec"
    resolved: Path = field(compare=False, repr=False, default=Path())


@dataclass(frozen=True)
class TreeSpec:
    """One validated tree file.

    Args:
        tree: the root node; None for a library file (subtrees only).
        subtrees: the subtrees defined in this file, by name.
        includes: the files included, in order.
        description: free text from the file.
        source: the file's path (not part of equality).
    """

    tree: Node | None
    subtrees: dict[str, Node] = field(default_factory=dict)
    includes: tuple[Include, ...] = ()
    description: str | None = None
    source: str = field(default="<python>", compare=False)

    def all_subtrees(self) -> dict[str, Node]:
        """Subtrees visible from this file: its own and, transitively, its includes'."""
        out: dict[str, Node] = {}
        seen: set[int] = set()

        def visit(spec: TreeSpec) -> None:
            if id(spec) in seen:
                return
            seen.add(id(spec))
            for inc in spec.includes:
                visit(inc.spec)
            out.update(spec.subtrees)

        visit(self)
        return out


# -- reading and checking one file -------------------------------------------------------------


class _Loader:
    """Reads a file and its includes, collecting every problem."""

    def __init__(self) -> None:
        self.problems: list[Problem] = []
        self.cache: dict[Path, TreeSpec | None] = {}
        self.leaves = leaf_types()

    # files

    def file(self, path: Path, chain: tuple[Path, ...]) -> TreeSpec | None:
        resolved = path.resolve()
        if resolved in self.cache:
            return self.cache[resolved]
        try:
            data, source = load_yaml(path)
        except UserError as exc:
            self.problems.extend(p for p in exc.problems if isinstance(p, Problem))
            self.cache[resolved] = None
            return None
        chk = Checker(source)
        _duplicate_keys(chk, path)
        spec = self._top(chk, data, path, chain + (resolved,))
        self.problems.extend(chk.problems)
        self.cache[resolved] = spec
        return spec

    def _top(self, chk: Checker, data: Any, path: Path, chain: tuple[Path, ...]) -> TreeSpec | None:
        if data is None:
            chk.fail((), "the file is empty: expected a mapping with 'tree:' (and maybe 'subtrees:', 'include:')")
            return None
        if chk.mapping((), data, optional=TOP_KEYS) is None:
            return None
        description = data.get("description")
        if description is not None and not isinstance(description, str):
            chk.fail(("description",), "expected text")
            description = None
        includes = self._includes(chk, data.get("include"), path, chain)
        subtrees: dict[str, Node] = {}
        raw = data.get("subtrees")
        if raw is not None and chk.mapping(("subtrees",), raw, allow_extra=True) is not None:
            for name, value in raw.items():
                where = ("subtrees", name)
                if not isinstance(name, str) or not name.isidentifier():
                    chk.fail(where, f"subtree name {name!r} must be a name like 'handle_door'")
                    continue
                node = self.node(chk, where, value)
                if node is not None:
                    subtrees[name] = node
        tree = None
        if "tree" in data:
            tree = self.node(chk, ("tree",), data["tree"])
        elif "subtrees" not in data:
            chk.fail((), "no 'tree:' and no 'subtrees:': nothing to load")
        return TreeSpec(tree=tree, subtrees=subtrees, includes=tuple(includes),
                        description=description, source=str(path))

    def _includes(self, chk: Checker, value: Any, path: Path, chain: tuple[Path, ...]) -> list[Include]:
        if value is None:
            return []
        if isinstance(value, str):
            chk.fail(("include",), f"expected a list of files, e.g. 'include: [{value}]'")
            return []
        if chk.sequence(("include",), value) is None:
            return []
        out = []
        for i, entry in enumerate(value):
            where = ("include", i)
            if not isinstance(entry, str) or not entry:
                chk.fail(where, "expected a file path relative to this file")
                continue
            target = (path.parent / entry)
            resolved = target.resolve()
            if resolved in chain:
                cycle = " -> ".join(p.name for p in chain[chain.index(resolved):]) + f" -> {resolved.name}"
                chk.fail(where, f"include cycle: {cycle}")
                continue
            if not target.is_file():
                chk.fail(where, f"cannot include '{entry}': no such file ({resolved})")
                continue
            spec = self.file(target, chain)
            if spec is not None:
                out.append(Include(path=entry, spec=spec, resolved=resolved))
        return out

    # nodes

    def node(self, chk: Checker, path: KeyPath, value: Any) -> Node | None:
        if not isinstance(value, dict):
            chk.fail(path, f"expected a node (a mapping such as '{{leaf: succeed}}'), got {describe(value)}")
            return None
        kinds = [k for k in KINDS if k in value]
        if not kinds:
            known = sorted({k for keys in _NODE_KEYS.values() for k in keys})
            hints = "".join(closest(str(k), KINDS) for k in value if k not in known)
            chk.fail(path, f"a node needs one of {', '.join(KINDS)}; got keys "
                           f"{', '.join(repr(k) for k in value) or 'none'}{hints}")
            return None
        if len(kinds) > 1:
            chk.fail(path, f"a node has exactly one of {', '.join(KINDS)}; got {' and '.join(kinds)}"
                           " (put one of them in 'children:' or 'child:')")
            return None
        kind = kinds[0]
        chk.mapping(path, value, optional=_NODE_KEYS[kind])
        origin = Origin(chk.source.name, tuple(path), chk.source.line(path), chk.source)
        name = self._name(chk, path + ("name",), value.get("name"))
        remap = self._remap(chk, path + ("remap",), value.get("remap"))
        if kind == "leaf":
            return self._leaf(chk, path, value, name, remap, origin)
        if kind == "decorator":
            return self._decorator(chk, path, value, name, remap, origin)
        if kind == "subtree":
            ref = value["subtree"]
            if not isinstance(ref, str) or not ref.isidentifier():
                chk.fail(path + ("subtree",), f"expected a subtree name, got {describe(ref)}")
                return None
            return SubtreeNode(subtree=ref, name=name, remap=remap, origin=origin)
        return self._composite(chk, path, value, kind, name, remap, origin)

    def _name(self, chk: Checker, path: KeyPath, value: Any) -> str | None:
        if value is None:
            return None
        if not isinstance(value, str) or not value.strip():
            chk.fail(path, f"a node name must be non-empty text, got {describe(value)}")
            return None
        return value

    def _remap(self, chk: Checker, path: KeyPath, value: Any) -> dict[str, str]:
        if value is None:
            return {}
        if chk.mapping(path, value, allow_extra=True) is None:
            return {}
        out = {}
        for key, target in value.items():
            bad = [v for v in (key, target) if not isinstance(v, str) or not KEY_PATTERN.match(v)]
            if bad:
                chk.fail(path + (key,), f"remap '{key}: {target}': {describe(bad[0])} is not a key name"
                                        " (letters, digits, '_', parts separated by '/')")
                continue
            out[key] = target
        return out

    def _leaf(self, chk, path, value, name, remap, origin) -> LeafNode | None:
        type_ = value["leaf"]
        if not isinstance(type_, str):
            chk.fail(path + ("leaf",), f"expected a leaf type name, got {describe(type_)}")
            return None
        cls = self.leaves.get(type_)
        if cls is None:
            hint = closest(type_, self.leaves) or " (`mazebt tree leaves` lists them)"
            chk.fail(path + ("leaf",), f"unknown leaf type '{type_}'{hint}")
            return None
        params = value.get("params")
        params = {} if params is None else params
        if chk.mapping(path + ("params",), params, allow_extra=True) is None:
            params = {}
        for pname, message in cls.param_problems(params):
            chk.fail(path + ("params",) + ((pname,) if pname is not None else ()), message)
        keys = cls.keys()
        for key in remap:
            if key not in keys:
                hint = closest(key, keys) or (f" (its keys: {', '.join(keys)})" if keys else " (it has none)")
                chk.fail(path + ("remap", key), f"leaf '{type_}' has no key '{key}' to remap{hint}")
        return LeafNode(type=type_, name=name, params=dict(params), remap=remap, origin=origin)

    def _decorator(self, chk, path, value, name, remap, origin) -> DecoratorNode | None:
        type_ = value["decorator"]
        dec = DECORATORS.get(type_) if isinstance(type_, str) else None
        if dec is None:
            hint = closest(str(type_), DECORATORS) or f" (known: {', '.join(DECORATORS)})"
            chk.fail(path + ("decorator",), f"unknown decorator {type_!r}{hint}")
        args = value.get("args")
        args = {} if args is None else args
        if chk.mapping(path + ("args",), args, allow_extra=True) is None:
            args = {}
        if dec is not None:
            for pname, message in param_problems(dec.params, args, f"decorator '{type_}'"):
                chk.fail(path + ("args",) + ((pname,) if pname is not None else ()), message)
            for key in dec.keys:
                if isinstance(args.get(key), str) and not KEY_PATTERN.match(args[key]):
                    chk.fail(path + ("args", key), f"'{args[key]}' is not a key name")
        if "child" not in value:
            chk.fail(path, "a decorator needs 'child:' (one node)")
            return None
        if isinstance(value["child"], list):
            chk.fail(path + ("child",), "a decorator has one child (a node), not a list;"
                                        " wrap several in a sequence")
            return None
        child = self.node(chk, path + ("child",), value["child"])
        if dec is None or child is None:
            return None
        return DecoratorNode(type=type_, child=child, name=name, args=dict(args), remap=remap, origin=origin)

    def _composite(self, chk, path, value, kind, name, remap, origin) -> CompositeNode | None:
        options = value[kind]
        opath = path + (kind,)
        if options is None:
            options = {}
        if chk.mapping(opath, options, optional=_OPTIONS[kind]) is None:
            options = {}
        if "name" in options:
            if name is not None:
                chk.fail(opath + ("name",), "the name is given twice (here and as 'name:' of the node)")
            name = self._name(chk, opath + ("name",), options["name"])
        memory = policy = synchronise = selected = None
        if kind in ("sequence", "selector"):
            memory = options.get("memory")
            if "memory" not in options:
                chk.fail(opath, f"a {kind} needs 'memory: true' (resume the running child) or"
                                f" 'memory: false' (re-check earlier children every tick), e.g. '{kind}: {{memory: false}}'")
            elif not isinstance(memory, bool):
                chk.fail(opath + ("memory",), f"expected true or false, got {describe(memory)}")
                memory = None
        else:
            policy = options.get("policy")
            if policy is not None and policy not in POLICIES:
                chk.fail(opath + ("policy",), f"unknown policy {policy!r}{closest(str(policy), POLICIES)}"
                                              f" (known: {', '.join(POLICIES)})")
                policy = None
            synchronise = options.get("synchronise")
            if synchronise is not None and not isinstance(synchronise, bool):
                chk.fail(opath + ("synchronise",), f"expected true or false, got {describe(synchronise)}")
                synchronise = None
            if synchronise is not None and policy == "success_on_one":
                chk.fail(opath + ("synchronise",), "'synchronise' applies to success_on_all and"
                                                   " success_on_selected only")
            raw_sel = options.get("selected")
            if policy == "success_on_selected":
                if raw_sel is None:
                    chk.fail(opath, "policy success_on_selected needs 'selected: [child names]'")
            elif raw_sel is not None:
                chk.fail(opath + ("selected",), "'selected' applies to policy success_on_selected only")
            if raw_sel is not None:
                if not isinstance(raw_sel, list) or not raw_sel or not all(isinstance(s, str) for s in raw_sel):
                    chk.fail(opath + ("selected",), "expected a non-empty list of child names")
                else:
                    selected = tuple(raw_sel)
        if "children" not in value:
            chk.fail(path, f"a {kind} needs 'children:' (a list of nodes)")
            return None
        raw = value["children"]
        if not isinstance(raw, list) or not raw:
            chk.fail(path + ("children",), f"expected a non-empty list of nodes, got {describe(raw)}")
            return None
        children = [self.node(chk, path + ("children", i), c) for i, c in enumerate(raw)]
        if any(c is None for c in children):
            return None
        return CompositeNode(kind=kind, children=tuple(children), name=name, memory=memory,
                             policy=policy, synchronise=synchronise, selected=selected,
                             remap=remap, origin=origin)


def _duplicate_keys(chk: Checker, path: Path) -> None:
    """A key written twice in one mapping: YAML keeps the last silently, we report it."""
    try:
        root = yaml.compose(path.read_text(encoding="utf-8"), Loader=yaml.SafeLoader)
    except (OSError, UnicodeDecodeError, yaml.YAMLError):
        return  # already reported by the YAML reader

    def walk(node: yaml.Node, where: KeyPath) -> None:
        if isinstance(node, yaml.MappingNode):
            seen: dict[Any, int] = {}
            for key, value in node.value:
                k = key.value if isinstance(key, yaml.ScalarNode) else None
                if k is not None and k in seen:
                    chk.problems.append(Problem(chk.source.name, format_path(where + (k,)),
                                                f"key '{k}' is written twice (also line {seen[k]});"
                                                " YAML would keep only the last", key.start_mark.line + 1))
                elif k is not None:
                    seen[k] = key.start_mark.line + 1
                walk(value, where + (k,))
        elif isinstance(node, yaml.SequenceNode):
            for i, item in enumerate(node.value):
                walk(item, where + (i,))

    if root is not None:
        walk(root, ())


# -- checks across nodes and files -------------------------------------------------------------


def children_of(node: Node) -> tuple[Node, ...]:
    if isinstance(node, CompositeNode):
        return node.children
    if isinstance(node, DecoratorNode):
        return (node.child,)
    return ()


def default_name(node: Node, subtrees: dict[str, Node]) -> str:
    """The name a node gets in the built tree when the file gives none."""
    if node.name:
        return node.name
    if isinstance(node, LeafNode):
        return node.type
    if isinstance(node, DecoratorNode):
        return node.type
    if isinstance(node, SubtreeNode):
        target = subtrees.get(node.subtree)
        return target.name if target is not None and target.name else node.subtree
    return node.kind


def _walk(node: Node):
    yield node
    for child in children_of(node):
        yield from _walk(child)


class _CrossCheck:
    """Checks that need the whole set of files: references, recursion, names, remaps."""

    def __init__(self, leaves: dict[str, type[Leaf]]):
        self.leaves = leaves
        self.problems: list[Problem] = []
        self.keys_memo: dict[int, frozenset[str]] = {}

    def spec(self, spec: TreeSpec, done: set[int]) -> None:
        if id(spec) in done:
            return
        done.add(id(spec))
        for inc in spec.includes:
            self.spec(inc.spec, done)
        scope = self._scope(spec)
        roots = list(spec.subtrees.values()) + ([spec.tree] if spec.tree is not None else [])
        for root in roots:
            for node in _walk(root):
                self._node(node, scope)
        self._recursion(spec, scope)

    def _scope(self, spec: TreeSpec) -> dict[str, Node]:
        """Visible subtrees; a name defined in two different files is an error."""
        scope: dict[str, Node] = {}
        seen: set[int] = set()

        def visit(s: TreeSpec) -> None:
            if id(s) in seen:
                return
            seen.add(id(s))
            for inc in s.includes:
                visit(inc.spec)
            for name, node in s.subtrees.items():
                if name in scope and scope[name] is not node:
                    self.problems.append(node.origin.problem(
                        f"subtree '{name}' is defined twice: here and at {scope[name].origin}; rename one"))
                scope[name] = node

        visit(spec)
        return scope

    def _node(self, node: Node, scope: dict[str, Node]) -> None:
        if isinstance(node, SubtreeNode) and node.subtree not in scope:
            hint = closest(node.subtree, scope) or (
                f" (known: {', '.join(sorted(scope))})" if scope else " (no subtrees are defined or included)")
            self.problems.append(node.origin.problem(f"unknown subtree '{node.subtree}'{hint}", ("subtree",)))
            return  # its remap cannot be checked against an unknown subtree
        children = children_of(node)
        if isinstance(node, CompositeNode):
            names: dict[str, int] = {}
            for i, child in enumerate(children):
                name = default_name(child, scope)
                if name in names:
                    self.problems.append(child.origin.problem(
                        f"two children of this {node.kind} are named '{name}' (also children[{names[name]}]);"
                        " give one a different 'name:'"))
                else:
                    names[name] = i
            if node.selected:
                for s in node.selected:
                    if s not in names:
                        self.problems.append(node.origin.problem(
                            f"'selected' names '{s}', which is not a child of this parallel"
                            f"{closest(s, names) or ' (children: ' + ', '.join(names) + ')'}",
                            (node.kind, "selected")))
        if node.remap and not isinstance(node, LeafNode):
            below = self.keys_below(node, scope, inner_only=True)
            for key in node.remap:
                if absolute_key(key) not in below:
                    shown = sorted(k.lstrip("/") for k in below)
                    self.problems.append(node.origin.problem(
                        f"remaps '{key}', but no leaf below this node uses that key"
                        f"{closest(key, shown) or ' (keys used: ' + (', '.join(shown) or 'none') + ')'}",
                        ("remap", key)))

    def keys_below(self, node: Node, scope: dict[str, Node], inner_only: bool = False,
                   stack: frozenset[int] = frozenset()) -> frozenset[str]:
        """Absolute key names used by the leaves under ``node``, as seen from ``node``'s parent.

        With ``inner_only`` the node's own remap is not applied (the names its remap may use).
        """
        if id(node) in stack:
            return frozenset()  # recursion: reported elsewhere
        stack = stack | {id(node)}
        if isinstance(node, LeafNode):
            cls = self.leaves.get(node.type)
            inner = frozenset(absolute_key(k) for k in (cls.keys() if cls else ()))
            remap = {absolute_key(k): absolute_key(v) for k, v in node.remap.items()}
        else:
            if isinstance(node, SubtreeNode):
                target = scope.get(node.subtree)
                inner = self.keys_below(target, scope, stack=stack) if target is not None else frozenset()
            else:
                inner = frozenset()
                for child in children_of(node):
                    inner |= self.keys_below(child, scope, stack=stack)
                if isinstance(node, DecoratorNode) and node.type in DECORATORS:
                    for k in DECORATORS[node.type].keys:
                        if isinstance(node.args.get(k), str):
                            inner |= {absolute_key(node.args[k])}
            remap = {absolute_key(k): absolute_key(v) for k, v in node.remap.items()}
        if inner_only:
            return inner
        return frozenset(remap.get(k, k) for k in inner)

    def _recursion(self, spec: TreeSpec, scope: dict[str, Node]) -> None:
        """A subtree may not contain itself, directly or through others."""
        reported: set[frozenset[str]] = set()

        def refs(node: Node) -> list[SubtreeNode]:
            return [n for n in _walk(node) if isinstance(n, SubtreeNode)]

        def visit(name: str, chain: tuple[str, ...]) -> None:
            for ref in refs(scope[name]):
                if ref.subtree not in scope:
                    continue
                if ref.subtree in chain:
                    members = chain[chain.index(ref.subtree):]
                    cycle = " -> ".join(members + (ref.subtree,))
                    if frozenset(members) not in reported:  # one report per cycle
                        reported.add(frozenset(members))
                        self.problems.append(ref.origin.problem(
                            f"subtree '{ref.subtree}' contains itself: {cycle}", ("subtree",)))
                    continue
                visit(ref.subtree, chain + (ref.subtree,))

        for name in spec.subtrees:
            visit(name, (name,))


# -- public API --------------------------------------------------------------------------------


def load_tree(path: str | Path) -> TreeSpec:
    """Read, validate and return a tree file and everything it includes.

    Args:
        path: the tree file.

    Returns:
        the validated spec.

    Raises:
        UserError: every problem found, each with file, line and node path.
    """
    loader = _Loader()
    path = Path(path)
    spec = loader.file(path, ())
    problems = list(loader.problems)
    if spec is not None and not problems:
        cross = _CrossCheck(loader.leaves)
        cross.spec(spec, set())
        problems.extend(cross.problems)
    if problems or spec is None:
        raise UserError(_dedupe(problems) or [Problem(str(path), "", "cannot load")])
    return spec


def _dedupe(problems: list[Problem]) -> list[Problem]:
    seen, out = set(), []
    for p in problems:
        if p not in seen:
            seen.add(p)
            out.append(p)
    return out


def build(spec: TreeSpec, clock: Callable[[], float] = time.monotonic) -> py_trees.behaviour.Behaviour:
    """Construct the py_trees tree a spec describes; nothing is ticked.

    Each built behaviour gets a ``spec_origin`` attribute (:class:`Origin`: file, node path,
    line) so logs can point back into the tree file, and ``spec_kind`` (leaf or decorator type,
    or composite kind) for the dumps; the root also gets ``tree_spec`` (the spec it was built from,
    e.g. for :func:`mazebt.bt.writer.write_tree`).

    Args:
        spec: a spec from :func:`load_tree` (or built in Python).
        clock: the tree's clock in seconds, used by ``timeout`` decorators; pass the robot's
            (simulated) time so timeouts do not depend on how fast the simulation runs.

    Returns:
        the root behaviour.

    Raises:
        UserError: a library file (no ``tree:``), or a leaf that refuses its parameters.
    """
    if spec.tree is None:
        raise UserError(Problem(spec.source, "", "this file defines subtrees only (no 'tree:'), so there"
                                                 " is nothing to run; add 'tree:' or include it from a tree file"))
    scope = spec.all_subtrees()
    leaves = leaf_types()
    problems: list[Problem] = []

    def make(node: Node, remaps: tuple[dict[str, str], ...], name: str | None, depth: int):
        # remaps: enclosing nodes' remaps, innermost first, keys and values absolute.
        if depth > 200:
            raise UserError(node.origin.problem("the tree is nested too deeply (recursive subtrees?)"))
        own = {absolute_key(k): absolute_key(v) for k, v in node.remap.items()}
        chain = (own,) + remaps if own else remaps

        def where(key: str) -> str:
            key = absolute_key(key)
            for m in chain:
                key = m.get(key, key)
            return key

        label = name or default_name(node, scope)
        try:
            if isinstance(node, LeafNode):
                cls = leaves[node.type]
                remap = {}
                for key in cls.keys():
                    located = where(key)
                    if located != absolute_key(key):
                        remap[key] = located
                behaviour = cls(name=label, remap=remap, **node.params)
            elif isinstance(node, SubtreeNode):
                behaviour = make(scope[node.subtree], chain, label, depth + 1)
                return behaviour  # the subtree's root keeps its own origin
            elif isinstance(node, DecoratorNode):
                child = make(node.child, chain, None, depth + 1)
                dec = DECORATORS[node.type]
                args = {p.name: (p.check(node.args[p.name]) if p.name in node.args else p.default)
                        for p in dec.params}
                behaviour = dec.make(label, child, args, BuildContext(clock=clock, key=where))
            else:
                children = [make(c, chain, None, depth + 1) for c in node.children]
                if node.kind == "sequence":
                    behaviour = py_trees.composites.Sequence(label, memory=bool(node.memory), children=children)
                elif node.kind == "selector":
                    behaviour = py_trees.composites.Selector(label, memory=bool(node.memory), children=children)
                else:
                    behaviour = py_trees.composites.Parallel(label, policy=_policy(node, children),
                                                             children=children)
        except UserError:
            raise
        except (TypeError, ValueError, AttributeError) as exc:
            # A leaf's own checks beyond its declarations, or a blackboard access conflict.
            problems.append(node.origin.problem(f"cannot build this node: {exc}"))
            return py_trees.behaviours.Dummy(label)
        behaviour.spec_origin = node.origin
        behaviour.spec_kind = node.kind if isinstance(node, CompositeNode) else node.type
        return behaviour

    root = make(spec.tree, (), None, 0)
    if problems:
        raise UserError(problems)
    root.tree_spec = spec
    return root


def _policy(node: CompositeNode, children: list[py_trees.behaviour.Behaviour]):
    policy = node.policy or "success_on_all"
    sync = {} if node.synchronise is None else {"synchronise": node.synchronise}
    if policy == "success_on_one":
        return py_trees.common.ParallelPolicy.SuccessOnOne()
    if policy == "success_on_selected":
        chosen = [c for c in children if c.name in set(node.selected or ())]
        return py_trees.common.ParallelPolicy.SuccessOnSelected(chosen, **sync)
    return py_trees.common.ParallelPolicy.SuccessOnAll(**sync)


def load_and_build(path: str | Path, clock: Callable[[], float] = time.monotonic):
    """:func:`load_tree` then :func:`build`; returns ``(spec, root)``."""
    spec = load_tree(path)
    return spec, build(spec, clock=clock)
