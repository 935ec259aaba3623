"""Run the speed benchmarks and write benchmarks/results/latest.json.

    python benchmarks/run_benchmarks.py            # full set (takes ~10 minutes, N up to 10^6)
    python benchmarks/run_benchmarks.py --quick    # smoke test
    python benchmarks/run_benchmarks.py --no-large # skip N = 10^6

The same as `granflow bench`. See benchmarks/README.md for the peers' numbers.
"""
import argparse
import sys
from pathlib import Path

from granflow.bench import main

if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--no-large", action="store_true")
    ap.add_argument("--out", default=str(Path(__file__).parent / "results" / "latest.json"))
    a = ap.parse_args()
    sys.exit(main(quick=a.quick, out=a.out, include_large=not a.no_large))
