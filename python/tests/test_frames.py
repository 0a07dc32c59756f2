"""The CSV parser behind every table: cells and dtypes for the text the station writes and for the
corners of CSV it may meet (quotes, CRLF, short and long lines, odd numbers, files in chunks)."""

from __future__ import annotations

import csv
import math

import numpy as np
import pandas as pd
import pytest

from contact_station import _frames

SCHEMA = {"op": "int", "n": "int", "x": "float", "word": "cat", "flag": "bool", "text": "str"}


def expected(path, header):
    """The file's rows as Python's csv module reads them: blank lines skipped, short rows padded."""
    with open(path, newline="") as f:
        rows = [r for r in csv.reader(f) if r][1:]
    return [(r + [""] * len(header))[: len(header)] for r in rows]


def assert_cells(df, path):
    header = list(df.columns)
    rows = expected(path, header)
    assert len(df) == len(rows)
    for name, col in zip(header, zip(*rows)):
        got = df[name].tolist()
        for i, (cell, v) in enumerate(zip(col, got)):
            if cell == "" and isinstance(v, str) and v == "":
                continue  # a str column's empty cell
            if cell == "":
                assert v is pd.NA or v is None or (isinstance(v, float) and math.isnan(v)), (name, i, v)
            elif isinstance(v, bool):
                assert cell == ("true" if v else "false"), (name, i, cell, v)
            elif isinstance(v, float):
                assert float(cell) == v and math.copysign(1, float(cell)) == math.copysign(1, v), (name, i, cell, v)
            elif isinstance(v, int):
                assert int(cell) == v, (name, i, cell, v)
            else:
                assert cell == v, (name, i, cell, v)


def write(tmp_path, text, newline="\n"):
    p = tmp_path / "t.csv"
    p.write_bytes(text.replace("\n", newline).encode())
    return p


CORNERS = (
    "op,n,x,word,flag,text\n"
    "1,5,0.7550,ok,true,a\n"
    "2,-17,-0.4610,ok,false,b\n"
    "3,0,,stopped,true,\n"
    "\n"
    "4,123456789012345678,123456.789012345,,false,c d\n"
    "5,7,1234567890.123456789,ok,true,e\n"
    "6,8,1e-3,ok,true,f\n"
    "7,9,+2.5,ok,true,g\n"
    "8,10,-0,ok,true,h\n"
    "9,11,.5,ok,true,i\n"
    "10,12,7.,ok,true,j\n"
    "11,13,0.1,ok,true\n"
    "12,14,2.25,ok,true,k,extra,cells\n"
    "13,15,99999999999999999999,ok,false,l"
)


@pytest.mark.parametrize("newline", ["\n", "\r\n"])
def test_every_cell_of_the_corners(tmp_path, newline):
    p = write(tmp_path, CORNERS, newline)
    df = _frames.frame(p, SCHEMA)
    assert_cells(df, p)
    assert df["op"].dtype == np.int64 and df["x"].dtype == np.float64
    assert df["n"].dtype == np.int64
    assert isinstance(df["word"].dtype, pd.CategoricalDtype)


def test_quoted_cells_go_through_the_csv_reader(tmp_path):
    p = write(tmp_path, 'op,word,text\n1,ok,"a, b"\n2,"two\nlines",plain\n3,ok,"say ""hi"""\n')
    df = _frames.frame(p, {"op": "int", "word": "cat", "text": "str"})
    assert df["word"].tolist() == ["ok", "two\nlines", "ok"]
    assert df["text"].tolist() == ["a, b", "plain", 'say "hi"']


def test_an_empty_integer_cell_makes_the_column_nullable(tmp_path):
    p = write(tmp_path, "op,n\n1,2\n2,\n")
    df = _frames.frame(p, {"op": "int", "n": "int"})
    assert df["n"].dtype == pd.Int64Dtype() and df["n"].tolist() == [2, pd.NA]


def test_columns_the_schema_does_not_name_get_a_kind_from_their_values(tmp_path):
    p = write(tmp_path, "a,b,c,d\n1,1.5,x,\n2,,y,3\n")
    df = _frames.frame(p, {})
    assert df["a"].dtype == np.int64 and df["b"].dtype == np.float64
    assert isinstance(df["c"].dtype, pd.CategoricalDtype) and df["d"].dtype == np.float64
    assert_cells(df, p)


def test_an_empty_file_has_its_columns_and_dtypes(tmp_path):
    df = _frames.frame(write(tmp_path, "op,x,word,flag\n"), SCHEMA)
    assert list(df.columns) == ["op", "x", "word", "flag"] and len(df) == 0
    assert df["op"].dtype == np.int64 and df["flag"].dtype == np.bool_


@pytest.mark.parametrize("cell,column", [("x", "n"), ("1.5", "n"), ("1.2.3", "x"), ("maybe", "flag")])
def test_a_cell_that_is_not_its_kind_names_its_row_and_column(tmp_path, cell, column):
    row = {"n": "1", "x": "0.5", "flag": "true"}
    row[column] = cell
    p = write(tmp_path, f"n,x,flag\n1,0.5,true\n{row['n']},{row['x']},{row['flag']}\n")
    with pytest.raises(ValueError, match=f"row 2, column {column}: a cell that is not its kind"):
        _frames.frame(p, SCHEMA)


def test_a_file_parsed_in_chunks_equals_its_rows(tmp_path):
    # Over 1 MB: cut into one chunk per core near the middle, where the rows are all "ok" (so
    # the second chunk meets its categories in another order); a category first seen late, an
    # empty int cell late.
    rng = np.random.default_rng(1)
    n = 70_000
    xs = rng.integers(-10**6, 10**6, n) / 1e4
    lines = ["op,n,x,word,flag"]
    for i in range(n):
        if abs(i - n // 2) < 2_000:
            word = "ok"
        else:
            word = "late" if i > n * 0.9 and i % 7 == 0 else ("ok" if i % 3 else "fail")
        count = "" if i == n - 5 else str(i % 11)
        lines.append(f"{i + 1},{count},{xs[i]:.4f},{word},{'true' if i % 2 else 'false'}")
    p = write(tmp_path, "\n".join(lines) + "\n")
    assert p.stat().st_size > 1 << 20
    df = _frames.frame(p, SCHEMA)
    assert len(df) == n and df["n"].dtype == pd.Int64Dtype()
    assert df["x"].tolist() == [float(f"{x:.4f}") for x in xs]
    assert df["word"].cat.categories.tolist() == ["fail", "ok", "late"]
    assert_cells(df, p)


def test_the_frame_from_a_dict_of_columns_equals_the_frame_from_blocks(tmp_path, monkeypatch):
    # The route for a pandas without create_dataframe_from_blocks.
    p = write(tmp_path, CORNERS)
    blocks = _frames.frame(p, SCHEMA)
    monkeypatch.setattr(_frames, "_from_blocks", None)
    pd.testing.assert_frame_equal(_frames.frame(p, SCHEMA), blocks)
