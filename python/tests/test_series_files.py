"""Issue 44: a sweep's series in Parquet by default, CSV on request; pandas reads the Parquet
files with the CSV's columns and, printed at the CSV's decimals, the CSV's very cells."""

import csv
import math

import pytest

import cpharness
from conftest import cli

CI_PAPER = "scenarios/ci/paper.toml"


def csv_cells(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def printed(value, like):
    """``value`` printed as the CSV prints a cell like ``like`` (its decimals, no "-0")."""
    if like in ("", "NaN"):
        return like if math.isnan(value) else f"{value!r} where the CSV has {like!r}"
    if like in ("inf", "-inf"):
        return like if value == float(like) else repr(value)
    decimals = len(like.split(".")[1]) if "." in like else 0
    text = f"{value:.{decimals}f}"
    return text[1:] if text.startswith("-") and set(text[1:]) <= set("0.") else text


@pytest.fixture(scope="module")
def both(root, harness_bin, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("series")
    cli(harness_bin, "sweep", CI_PAPER, "--out", tmp / "parquet", "--quiet", "--jobs", "2")
    cli(harness_bin, "sweep", CI_PAPER, "--out", tmp / "csv", "--quiet", "--jobs", "2", "--series", "csv")
    return tmp / "parquet", tmp / "csv"


def test_read_parquet_has_the_csv_columns_and_prints_as_its_cells(both):
    pandas = pytest.importorskip("pandas")
    pytest.importorskip("pyarrow")
    parquet, text = both
    files = sorted((parquet / "series").iterdir())
    assert len(files) > 10 and all(f.suffix == ".parquet" for f in files)
    cells = 0
    for f in files:
        frame = pandas.read_parquet(f)
        header, rows = csv_cells(text / "series" / (f.stem + ".csv"))
        assert list(frame.columns) == header, f.name
        assert len(frame) == len(rows), f.name
        assert str(frame["contacts"].dtype) == "int64"
        assert all(str(frame[c].dtype) == "float64" for c in header if c != "contacts")
        for k, name in enumerate(header):
            column = frame[name].tolist()
            for value, row in zip(column, rows):
                assert printed(value, row[k]) == row[k], (f.name, name, value, row[k])
                cells += 1
    assert cells > 100_000


def test_the_tables_are_the_same_but_for_the_series_file_named(both):
    parquet, text = both
    for name in ("table5.csv", "segments.csv", "cycles.csv", "stats.csv"):
        assert (parquet / name).read_bytes() == (text / name).read_bytes(), name
    a = (parquet / "runs.csv").read_text().replace(".parquet", ".csv")
    assert a == (text / "runs.csv").read_text()


def test_the_package_reads_either_file(root, both, tmp_path):
    parquet, text = both
    name = sorted((parquet / "series").iterdir())[0].stem
    a = cpharness.read_series(parquet / "series" / f"{name}.parquet")
    b = cpharness.read_series(text / "series" / f"{name}.csv")
    assert list(a.keys()) == list(b.keys())
    for column in a.keys():
        x, y = list(a[column]), list(b[column])
        assert len(x) == len(y) > 10
        for u, v in zip(x, y):
            assert (math.isnan(u) and math.isnan(v)) or abs(u - v) < 1e-3, (column, u, v)
    results = cpharness.sweep(CI_PAPER, jobs=2, out=tmp_path / "py", filter="method=cp-opt")
    run_id = list(results.runs["run_id"])[0]
    series = results.series(run_id)
    assert len(series["t_s"]) > 10 and "q7_rad" in series.keys()
    in_memory = cpharness.sweep(CI_PAPER, jobs=2, filter="method=cp-opt")
    with pytest.raises(cpharness.HarnessError, match="pass out="):
        in_memory.series(run_id)
    with pytest.raises(KeyError):
        results.series("no-such-run")
