"""The folder of a sweep on disk: its manifest, its table, one writer at a time.

``DIR/sweep.yaml`` is the manifest: the base scenario and the settings the
sweep was started with (:data:`MANIFEST_FIELDS`), written atomically before
any row. Opening a folder whose manifest differs from the sweep's is
refused, naming what differs, and so is opening a non-empty folder that has
no manifest, so rows of different sweeps never share a table, and a folder
that holds a symbolic link anywhere (the tool writes none). A refused
folder is left as it was found.
:class:`SweepFolder` holds a :class:`~safeadmit_drake.results_folder.FolderLock`
while it is open, which refuses a second writer.

``DIR/results.csv`` is the record (:class:`ResultsFile`): each finished
point's row is one line, appended with a single ``os.write`` on an
``O_APPEND`` descriptor and then fsynced, so a killed sweep keeps every row
it wrote. A line without its newline (the sweep was killed while writing
it) is cut off when the folder is opened again. Each row has a ``key``
(:attr:`safeadmit_drake.sweep.SweepPoint.key`) and an ``error`` cell
(empty for a finished run); line breaks in a cell are written as spaces.
Compacting reads the file again and keeps the newest row of each key, so
no row on disk is lost. ``DIR/results.parquet`` is a typed copy, written
with pandas and pyarrow when they are installed.
"""

import csv
import importlib.util
import io
import json
import os
import pathlib

import yaml

from safeadmit_drake.errors import ScenarioError
from safeadmit_drake.results_folder import (
    LOCK_NAME,
    FolderLock,
    atomic_path,
    atomic_write_text,
    check_own,
    remove_temporary,
)

CSV_NAME = "results.csv"
PARQUET_NAME = "results.parquet"
MANIFEST_NAME = "sweep.yaml"

MANIFEST_FORMAT = 1
"""The version of the manifest's layout, its ``format`` field."""

MANIFEST_FIELDS = {
    "format": "the manifest format",
    "scenario": "the scenario",
    "config": "--config",
    "overrides": "--set",
    "duration": "--duration",
    "controllers": "--controller",
    "grid": "--grid",
    "base_scenario": "the resolved base scenario",
    "points": "the runs",
}
"""The fields of ``sweep.yaml``, each with the name a refusal gives it.

``config`` is the text of the ``--config`` file (or null), ``overrides``
the ``--set`` strings, ``duration`` the ``--duration`` (or null),
``controllers`` the controller names, ``grid`` each grid path with its
value texts, and ``base_scenario`` the YAML dump of the scenario with the
config, overrides and duration applied.
"""

_APPEND_FLAGS = os.O_WRONLY | os.O_APPEND | os.O_CLOEXEC | os.O_NOFOLLOW
"""How ``results.csv`` is opened to append: never through a link."""

INCOMPLETE_ROW = "incomplete row in results.csv"
"""The ``error`` of a row read without an ``error`` cell."""

class _BlockStyleDumper(yaml.SafeDumper):
    """A YAML dumper that writes multi-line strings (the base scenario, the config) as ``|`` blocks."""


_BlockStyleDumper.add_representer(
    str,
    lambda dumper, text: dumper.represent_scalar(
        "tag:yaml.org,2002:str", text, style="|" if "\n" in text else None
    ),
)


def dump_manifest(manifest):
    """The YAML text of a manifest."""
    return yaml.dump(manifest, Dumper=_BlockStyleDumper, sort_keys=False, allow_unicode=True)


class SweepFolder:
    """The output folder of one sweep, locked, checked against its manifest (a context manager).

    Entering it takes the folder's lock, then reads ``sweep.yaml``, or
    writes it when the folder is new or empty, and opens ``results.csv``.

    Parameters
    ----------
    path : path-like
        Created if needed.
    manifest : dict
        The sweep's :data:`MANIFEST_FIELDS`.
    columns : list of str
        The columns of the coming rows.
    manifest_name : str
        The manifest's file name (``sweep.yaml``; a campaign's is ``campaign.yaml``).
    differences : callable
        ``(recorded, wanted) -> list of str``: what differs between the
        manifest on disk and this one (:func:`manifest_differences`).

    Attributes
    ----------
    rows : dict
        Key -> the newest row (on disk or appended since opening).
    repaired : int
        Bytes of a partial last line cut off ``results.csv`` on opening.

    Raises
    ------
    ScenarioError
        On entry, naming ``--out``: another process holds the lock; the
        manifest differs (the message says in which fields); the folder is
        not empty but has no manifest; it, or anything in it, is a symbolic
        link; or it cannot be created. The folder is then left as it was.
    """

    def __init__(self, path, manifest, columns, manifest_name=MANIFEST_NAME, differences=None):
        self.path = pathlib.Path(path)
        self.manifest = manifest
        self.columns = list(columns)
        self.manifest_name = manifest_name
        self.differences = differences or manifest_differences
        self.rows = {}
        self.repaired = 0
        self._lock = None
        self._results = None

    @property
    def csv_path(self):
        """``results.csv`` of the folder."""
        return self.path / CSV_NAME

    def __enter__(self):
        lock = FolderLock(self.path, check=self._check)
        lock.__enter__()
        try:
            self._adopt()
            self._results = ResultsFile(self.csv_path, self.columns)
        except BaseException:
            lock.__exit__(None, None, None)
            raise
        self._lock = lock
        self.rows = self._results.rows
        self.repaired = self._results.repaired
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def _check(self):
        """Refuse the folder unless it is empty or this sweep's; reads only."""
        for folder, names, files in os.walk(self.path):
            for name in [*names, *files]:
                if os.path.islink(os.path.join(folder, name)):
                    raise ScenarioError(
                        "--out",
                        f"{os.path.join(folder, name)} is a symbolic link; safeadmit writes nothing "
                        "through one, and a folder of its own holds none",
                    )
        check_own(self.path / CSV_NAME)
        manifest_path = self.path / self.manifest_name
        if check_own(manifest_path):
            try:
                recorded = yaml.safe_load(manifest_path.read_bytes())
            except yaml.YAMLError as error:
                raise ScenarioError("--out", f"{manifest_path} is not a sweep manifest: {error}") from None
            wanted = yaml.safe_load(dump_manifest(self.manifest))  # as it would read back
            differences = self.differences(recorded, wanted)
            if differences:
                kind = self.manifest_name.split(".")[0]
                raise ScenarioError(
                    "--out",
                    f"{self.path} holds another {kind} ({'; '.join(differences)}); run the command "
                    "that made it to resume it, or choose another folder",
                )
            return
        held = sorted(entry.name for entry in self.path.iterdir() if entry.name != LOCK_NAME)
        if held:
            shown = ", ".join(held[:5]) + (f" and {len(held) - 5} more" if len(held) > 5 else "")
            raise ScenarioError(
                "--out",
                f"{self.path} is not empty and has no {self.manifest_name}, so it is not a "
                f"{self.manifest_name.split('.')[0]} folder "
                f"(it holds {shown}); choose a new or empty folder",
            )

    def _adopt(self):
        """Remove the temporary files of a writer cut short, and write the manifest into a new folder."""
        remove_temporary(self.path)  # only this sweep writes here while it holds the lock
        manifest_path = self.path / self.manifest_name
        if not manifest_path.exists():
            atomic_write_text(manifest_path, dump_manifest(self.manifest))

    def done(self, key):
        """Whether ``key`` has a row without an error."""
        row = self.rows.get(key)
        return row is not None and not row["error"]

    def append(self, row):
        """Write one row to ``results.csv``; see :meth:`ResultsFile.append`."""
        self._results.append(row)

    def finish(self):
        """Compact ``results.csv`` and write ``results.parquet`` from it.

        Returns
        -------
        pathlib.Path or None
            The Parquet file, or None without pandas and pyarrow.
        """
        self._results.compact()
        return write_parquet(self.path)

    def close(self):
        """Close ``results.csv`` (compacting it) and release the lock."""
        if self._results is not None:
            self._results.close()
            self._results = None
        if self._lock is not None:
            self._lock.__exit__(None, None, None)
            self._lock = None


def manifest_differences(recorded, wanted):
    """What differs between two manifests, one phrase per field of :data:`MANIFEST_FIELDS`.

    Two manifests whose points are the same runs (the same keys) over the
    same grid paths are one sweep, however their values are written
    (``1e-3`` or ``0.001``, ``--duration 12`` or ``--set duration=12``).
    The base scenario and the runs follow from the other fields, so they
    are named only when those agree (the named scenario itself changed).
    """
    if not isinstance(recorded, dict):
        recorded = {}
    same_runs = recorded.get("points") is not None and recorded.get("points") == wanted.get("points")
    if same_runs and list(recorded.get("grid") or {}) == list(wanted.get("grid") or {}):
        return []
    differences = []
    for field, label in MANIFEST_FIELDS.items():
        old, new = recorded.get(field), wanted.get(field)
        if old == new:
            continue
        if field == "config" and old and new:
            differences.append(f"another {label} text")
        elif field == "config":
            differences.append(f"{label}: {_given(old)} in the folder, {_given(new)} now")
        elif field == "base_scenario":
            if not differences:
                differences.append(f"{label}: {_first_difference(old, new)}")
        elif field == "points":
            if not differences:
                count = f"{len(old or [])} in the folder, {len(new or [])} now"
                differences.append(f"{label}: {count}, not the same")
        else:
            differences.append(f"{label}: {json.dumps(old)} in the folder, {json.dumps(new)} now")
    return differences


def _given(text):
    return "given" if text else "none"


def _first_difference(old, new, path=""):
    """The first field that differs between two scenario dumps, as ``path: old … new``."""
    if isinstance(old, str) and isinstance(new, str):
        try:
            old, new = yaml.safe_load(old), yaml.safe_load(new)
        except yaml.YAMLError:
            return "another text"
    if isinstance(old, dict) and isinstance(new, dict):
        for name in [*old, *(name for name in new if name not in old)]:
            if old.get(name) != new.get(name):
                return _first_difference(old.get(name), new.get(name), f"{path}.{name}" if path else name)
    return f"{path or 'the text'} is {json.dumps(old)} in the folder, {json.dumps(new)} now"


class ResultsFile:
    """``results.csv`` of a sweep: read the rows on disk, append new ones, compact.

    Opening cuts off a last line that has no newline (``repaired`` counts
    its bytes) and adds the ``columns`` the header lacks (rewriting the
    file once); columns the header has are kept.

    Parameters
    ----------
    path : path-like
    columns : list of str
        Columns the coming rows may have.

    Attributes
    ----------
    rows : dict
        Key -> the newest row; a row read without an ``error`` cell gets
        :data:`INCOMPLETE_ROW`.
    repaired : int
    """

    def __init__(self, path, columns):
        self.path = pathlib.Path(path)
        self.repaired = _cut_partial_line(self.path)
        header, self.rows = _read_rows(self.path)
        self.columns = header + [name for name in columns if name not in header]
        self._fd = None
        if self.columns != header:
            self._rewrite()
        self._fd = os.open(self.path, _APPEND_FLAGS)
        self._appended = False

    def append(self, row):
        """Append ``row`` as one line with a single write, then fsync it."""
        data = _encode(self.columns, row)
        while data:  # one write on a regular file; the loop only finishes a short write
            data = data[os.write(self._fd, data) :]
        os.fsync(self._fd)
        self.rows[row["key"]] = row
        self._appended = True

    def compact(self):
        """Rewrite the file with one row per key, the newest, if rows were appended since."""
        if self._appended:
            self._rewrite()

    def close(self):
        """Compact and close the file."""
        self.compact()
        os.close(self._fd)

    def _rewrite(self):
        """Re-read the file and replace it atomically with one record per key and the full header."""
        header, records = _read_records(self.path)
        key = header.index("key") if "key" in header else None
        newest = {}
        for number, record in enumerate(records):
            newest[record[key] if key is not None and key < len(record) else number] = record
        columns = header + [name for name in self.columns if name not in header]
        with atomic_path(self.path) as tmp:
            with open(tmp, "w", newline="") as stream:
                writer = csv.writer(stream, lineterminator="\n")
                writer.writerow(columns)
                writer.writerows(newest.values())
                stream.flush()
                os.fsync(stream.fileno())
        self.columns = columns
        if self._fd is not None:  # the old descriptor still points at the replaced file
            os.close(self._fd)
            self._fd = os.open(self.path, _APPEND_FLAGS)
        self._appended = False


def _encode(columns, row):
    """One CSV line of ``row`` in ``columns`` order, as bytes ending in its only newline."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, columns, restval="", lineterminator="\n")
    writer.writerow({name: _one_line(value) for name, value in row.items()})
    return buffer.getvalue().encode()


def _one_line(value):
    if isinstance(value, str):
        return value.replace("\r", " ").replace("\n", " ")
    return value


def _cut_partial_line(path):
    """Truncate ``path`` after its last newline; the number of bytes cut (0 if none or no file)."""
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        return 0
    end = data.rfind(b"\n") + 1
    if end < len(data):
        os.truncate(path, end)
    return len(data) - end


def _read_rows(path):
    """The header and the newest row of each key (see :attr:`ResultsFile.rows`) of ``path``."""
    header, records = _read_records(path)
    rows = {}
    for record in records:
        row = dict(zip(header, record, strict=False))  # a short record lacks cells
        row.setdefault("error", INCOMPLETE_ROW)
        rows[row.get("key")] = row
    return header, rows


def finished_keys(out_dir):
    """The keys whose newest row in ``out_dir/results.csv`` has no error, as the file is now."""
    _, rows = _read_rows(pathlib.Path(out_dir) / CSV_NAME)
    return {key for key, row in rows.items() if not row["error"]}


def _read_records(path):
    """The header and the records (lists of cells) of the complete lines of ``path``."""
    try:
        text = path.read_bytes().decode()
    except FileNotFoundError:
        return [], []
    lines = text.split("\n")[:-1]  # the part after the last newline is not a complete line
    records = [next(csv.reader([line])) for line in lines if line]
    return (records[0], records[1:]) if records else ([], [])


def has_parquet_support():
    """Whether pandas and pyarrow are importable."""
    return all(importlib.util.find_spec(name) is not None for name in ("pandas", "pyarrow"))


def write_parquet(out_dir):
    """Write ``results.parquet`` from ``results.csv`` atomically, if pandas and pyarrow exist.

    Returns
    -------
    pathlib.Path or None
        The Parquet file, or None without pandas and pyarrow.
    """
    if not has_parquet_support():
        return None
    path = pathlib.Path(out_dir) / PARQUET_NAME
    frame = load_results(out_dir, prefer_parquet=False)
    with atomic_path(path) as tmp:
        frame.to_parquet(tmp, index=False)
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
