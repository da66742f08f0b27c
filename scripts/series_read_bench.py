#!/usr/bin/env python3
"""Reads every series file of two sweeps' folders back with pandas, alternately, and prints the
fastest of a few rounds of each: `pandas.read_csv` on one sweep's `series/*.csv` (`--series
csv`) against `pandas.read_parquet` on the other's `series/*.parquet` (issue 44). Needs pandas
and pyarrow.

    python scripts/series_read_bench.py results-csv results --rounds 3
"""

import argparse
import sys
import time
from pathlib import Path

import pandas


def read_all(files, read):
    rows = 0
    for f in files:
        rows += len(read(f))
    return rows


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv_sweep", type=Path, help="a sweep's folder written with --series csv")
    ap.add_argument("parquet_sweep", type=Path, help="the same sweep's folder written with Parquet series")
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    csv_files = sorted((args.csv_sweep / "series").glob("*.csv"))
    parquet_files = sorted((args.parquet_sweep / "series").glob("*.parquet"))
    if not csv_files or len(csv_files) != len(parquet_files):
        print(
            f"series_read_bench: {len(csv_files)} CSV and {len(parquet_files)} Parquet series; give two folders of the same sweep",
            file=sys.stderr,
        )
        return 2
    best = {"csv": float("inf"), "parquet": float("inf")}
    rows = {}
    for _ in range(args.rounds):
        for name, files, read in (
            ("csv", csv_files, pandas.read_csv),
            ("parquet", parquet_files, pandas.read_parquet),
        ):
            start = time.perf_counter()
            rows[name] = read_all(files, read)
            best[name] = min(best[name], time.perf_counter() - start)
    if rows["csv"] != rows["parquet"]:
        print(f"series_read_bench: {rows['csv']} CSV rows against {rows['parquet']} Parquet rows", file=sys.stderr)
        return 1
    size = {
        "csv": sum(f.stat().st_size for f in csv_files),
        "parquet": sum(f.stat().st_size for f in parquet_files),
    }
    print(f"{len(csv_files)} series, {rows['csv']} rows, pandas {pandas.__version__}, fastest of {args.rounds}:")
    for name in ("csv", "parquet"):
        print(f"  {name:8} {best[name]:7.2f} s  {size[name] / 1e6:7.1f} MB")
    print(f"  read_parquet / read_csv: {best['parquet'] / best['csv']:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
