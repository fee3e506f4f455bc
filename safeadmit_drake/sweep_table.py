"""The table of a sweep on disk: ``results.csv`` row by row, ``results.parquet`` at the end.

The CSV is the record: :class:`ResultsFile` appends one row per finished
point and flushes it, so a killed sweep keeps every row it wrote; a line
cut short by the kill is ignored when the file is read again. Each row has
a ``key`` (:attr:`safeadmit_drake.sweep.SweepPoint.key`) and an ``error``
cell (empty for a finished run). The Parquet file is a typed copy written
with pandas and pyarrow when they are installed.
"""

import csv
import importlib.util
import os
import pathlib

CSV_NAME = "results.csv"
PARQUET_NAME = "results.parquet"


class ResultsFile:
    """``results.csv`` of a sweep: read the finished rows, append new ones.

    A row whose ``error`` cell is missing (a line cut short when a process
    was killed while writing it) counts as not written.

    Parameters
    ----------
    path : path-like
    columns : list of str
        Columns the coming rows may have; columns that the file lacks are
        added (the file is rewritten once), columns it has are kept.
    """

    def __init__(self, path, columns):
        self.path = pathlib.Path(path)
        self.rows = {}
        header = []
        if self.path.exists():
            header, self.rows = _read_csv(self.path)
        self.columns = header + [name for name in columns if name not in header]
        if self.columns != header:
            self._rewrite()
        elif not _ends_with_newline(self.path):
            with open(self.path, "a", newline="") as stream:
                stream.write("\n")
        self._stream = open(self.path, "a", newline="")
        self._writer = csv.DictWriter(self._stream, self.columns, restval="")

    def done(self, key):
        """Whether ``key`` has a row without an error."""
        row = self.rows.get(key)
        return row is not None and not row["error"]

    def append(self, row):
        """Write one row and flush it to the operating system."""
        self._writer.writerow(row)
        self._stream.flush()
        self.rows[row["key"]] = row

    def close(self):
        """Close the file and rewrite it with one row per key (the newest)."""
        self._stream.close()
        self._rewrite()

    def _rewrite(self):
        tmp = self.path.with_suffix(".csv.tmp")
        with open(tmp, "w", newline="") as stream:
            writer = csv.DictWriter(stream, self.columns, restval="")
            writer.writeheader()
            writer.writerows(self.rows.values())
        tmp.replace(self.path)


def _read_csv(path):
    with open(path, newline="") as stream:
        reader = csv.DictReader(stream)
        rows = {row["key"]: row for row in reader if row.get("error") is not None}
        return list(reader.fieldnames or []), rows


def _ends_with_newline(path):
    with open(path, "rb") as stream:
        stream.seek(0, os.SEEK_END)
        if stream.tell() == 0:
            return True
        stream.seek(-1, os.SEEK_END)
        return stream.read(1) == b"\n"


def has_parquet_support():
    """Whether pandas and pyarrow are importable."""
    return all(importlib.util.find_spec(name) is not None for name in ("pandas", "pyarrow"))


def write_parquet(out_dir):
    """Write ``results.parquet`` from ``results.csv`` if pandas and pyarrow exist.

    Returns
    -------
    pathlib.Path or None
        The Parquet file, or None without pandas and pyarrow.
    """
    if not has_parquet_support():
        return None
    path = pathlib.Path(out_dir) / PARQUET_NAME
    load_results(out_dir, prefer_parquet=False).to_parquet(path, index=False)
    return path


def load_results(out_dir, prefer_parquet=True):
    """The sweep table of ``out_dir`` as a pandas DataFrame, one row per point.

    Reads ``results.parquet`` when it exists and is not older than
    ``results.csv``, the CSV otherwise. ``error`` is ``""`` for finished runs.

    Raises
    ------
    ImportError
        When pandas is not installed.
    """
    import pandas as pd

    out = pathlib.Path(out_dir)
    csv_path, parquet_path = out / CSV_NAME, out / PARQUET_NAME
    if (
        prefer_parquet
        and parquet_path.exists()
        and (not csv_path.exists() or parquet_path.stat().st_mtime >= csv_path.stat().st_mtime)
    ):
        return pd.read_parquet(parquet_path)
    frame = pd.read_csv(csv_path, keep_default_na=False, na_values=[""], dtype={"error": str})
    frame["error"] = frame["error"].fillna("")
    return frame.drop_duplicates("key", keep="last").reset_index(drop=True)
