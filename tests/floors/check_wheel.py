"""Check a built wheel against the source tree: every module and data file of src/granflow
(the case TOML files included) is inside it, and so is the ``granflow`` console script.

    python tests/floors/check_wheel.py dist/granflow-*.whl
"""
from __future__ import annotations

import sys
import zipfile
from pathlib import Path

SRC = Path(__file__).resolve().parents[2] / "src"
SKIP_SUFFIXES = {".pyc", ".nbi", ".nbc"}


def main(argv: list[str]) -> int:
    """Exit 1 with the missing files listed, else print a one-line count."""
    if len(argv) != 1:
        raise SystemExit("usage: check_wheel.py WHEEL")
    names = set(zipfile.ZipFile(argv[0]).namelist())
    want = sorted(p.relative_to(SRC).as_posix() for p in (SRC / "granflow").rglob("*")
                  if p.is_file() and "__pycache__" not in p.parts and p.suffix not in SKIP_SUFFIXES)
    missing = [w for w in want if w not in names]
    entry = [n for n in names if n.endswith(".dist-info/entry_points.txt")]
    scripts = zipfile.ZipFile(argv[0]).read(entry[0]).decode() if entry else ""
    if "granflow = granflow.cli:main" not in scripts:
        missing.append("the console script granflow = granflow.cli:main")
    cases = [w for w in want if w.startswith("granflow/cases/")]
    if missing:
        print(f"{argv[0]}: missing {len(missing)} of {len(want)}:", *missing, sep="\n  ")
        return 1
    print(f"{Path(argv[0]).name}: all {len(want)} files of src/granflow ({len(cases)} case files) "
          "and the granflow script")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
