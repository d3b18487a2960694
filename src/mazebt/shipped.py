"""Finding shipped files (worlds, trees, suites) by name, or any file by path."""

from __future__ import annotations

from pathlib import Path

from mazebt.errors import Problem, UserError, closest

DATA = Path(__file__).resolve().parent / "data"


def names(folder: Path) -> list[str]:
    """The shipped names in a data folder (file stems)."""
    return sorted(p.stem for p in folder.glob("*.yaml"))


def resolve(name_or_path: str, folder: Path, what: str) -> Path:
    """An existing file, else the shipped file of that name in ``folder``.

    A folder of the same name in the working directory (say a run's output folder) does not
    hide a shipped file.

    Raises:
        UserError: neither exists; the message lists the shipped names and the closest one.
    """
    p = Path(name_or_path)
    if p.is_file():
        return p
    if p.suffix not in (".yaml", ".yml"):
        cand = folder / f"{name_or_path}.yaml"
        if cand.is_file():
            return cand
    known = names(folder)
    if p.suffix in (".yaml", ".yml") or p.exists():
        raise UserError(Problem(str(p), "", f"no such {what} file"
                                + (" (it is a folder)" if p.is_dir() else "")))
    raise UserError(Problem(name_or_path, "", f"neither a file nor a shipped {what}"
                            + closest(name_or_path, known) + f"; shipped: {', '.join(known)}"))
