"""Print pip/uv constraints that pin each runtime dependency of pyproject.toml at its floor.

    python tests/floors/constraints.py [pyproject.toml] > floors.txt
    python tests/floors/constraints.py --check      (in the environment installed with them)

Each ``name>=X`` of ``[project] dependencies`` becomes ``name==X`` (X.Y means X.Y.0), so that
installing the wheel with these constraints gets the lowest versions the package admits for its
direct dependencies (the transitive ones at their newest compatible). A dependency without a
``>=`` floor is an error: every floor is meant to be tested. ``--check`` then verifies that the
running environment has exactly those versions and imports granflow from an installation, not
from this source tree.
"""
from __future__ import annotations

import re
import sys
import tomllib
from pathlib import Path

_REQ = re.compile(r"^\s*([A-Za-z0-9][A-Za-z0-9._-]*)\s*(\[[^\]]*\])?\s*>=\s*([0-9][0-9A-Za-z.]*)\s*$")


def floors(pyproject: Path) -> dict[str, str]:
    """name -> floor version of each runtime dependency."""
    deps = tomllib.loads(pyproject.read_text())["project"]["dependencies"]
    out = {}
    for dep in deps:
        spec = dep.split(";")[0]
        m = _REQ.match(spec)
        if m is None:
            raise SystemExit(f"{pyproject}: {dep!r} has no single '>=' floor to test")
        out[m.group(1)] = m.group(3)
    return out


def _release(version: str) -> tuple[int, ...]:
    parts = [int(p) for p in re.findall(r"\d+", version.split("+")[0])[:3]]
    return tuple(parts + [0] * (3 - len(parts)))


def check(pyproject: Path) -> int:
    """Exit 1 unless each dependency is installed at its floor and granflow is not this tree."""
    from importlib import metadata

    import granflow

    bad = []
    for name, floor in floors(pyproject).items():
        have = metadata.version(name)
        if _release(have) != _release(floor):
            bad.append(f"{name} {have} (floor {floor})")
    src = pyproject.parent / "src"
    if Path(granflow.__file__).resolve().is_relative_to(src.resolve()):
        bad.append(f"granflow imported from the source tree {granflow.__file__}")
    if bad:
        print("not at the floors:", *bad, sep="\n  ")
        return 1
    print("at the floors:", ", ".join(f"{n} {metadata.version(n)}" for n in floors(pyproject)),
          f"(granflow {metadata.version('granflow')} from {Path(granflow.__file__).parent})")
    return 0


def main(argv: list[str]) -> int:
    """Print the constraints, or check them with ``--check``."""
    checking = "--check" in argv
    argv = [a for a in argv if a != "--check"]
    path = Path(argv[0]) if argv else Path(__file__).resolve().parents[2] / "pyproject.toml"
    if checking:
        return check(path)
    for name, version in floors(path).items():
        print(f"{name}=={version}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
