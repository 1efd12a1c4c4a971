"""Results on disk: ``DIR/results.parquet/`` is a folder of Parquet part files, one dataset.

Parts are written as results arrive (``part-<run>-<n>.parquet``, each written under a hidden
name and renamed, so a killed sweep leaves only whole parts) and read together with
``pyarrow.dataset.dataset(DIR / "results.parquet")`` or :func:`read_results`.  A column whose
first parts hold only nulls is typed by its later parts; :func:`normalize` rewrites those
early parts once a run completes, so every part then has the same schema.
"""

from __future__ import annotations

import json
import os
import time
import uuid
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.dataset as pads
import pyarrow.parquet as pq

from pedalpath.exceptions import DesignError

RESULTS = "results.parquet"
MANIFEST = "sweep.json"


def results_dir(out: str | os.PathLike[str]) -> Path:
    """The folder of part files inside the output folder ``out``."""
    return Path(out) / RESULTS


def part_files(out: str | os.PathLike[str]) -> list[Path]:
    """The finished part files of ``out``, sorted by name."""
    d = results_dir(out)
    return sorted(d.glob("part-*.parquet")) if d.is_dir() else []


class PartWriter:
    """Buffer result rows and write them as part files every ``flush_seconds`` (or rows)."""

    def __init__(self, out: str | os.PathLike[str], columns: Sequence[str], *,
                 flush_seconds: float = 2.0, flush_rows: int = 5000) -> None:
        self.dir = results_dir(out)
        self.dir.mkdir(parents=True, exist_ok=True)
        self.columns = list(columns)
        self.types: dict[str, pa.DataType] = {"sample_id": pa.string(), "status": pa.string(),
                                              "error": pa.string(), "seconds": pa.float64()}
        self.flush_seconds, self.flush_rows = flush_seconds, flush_rows
        self.run = f"{time.strftime('%Y%m%dT%H%M%S')}-{uuid.uuid4().hex[:6]}"
        self._rows: list[Mapping[str, Any]] = []
        self._last = time.monotonic()
        self.n_parts = 0
        self.n_rows = 0

    def add(self, rows: Sequence[Mapping[str, Any]]) -> None:
        """Queue ``rows``; write a part when the buffer is old or large enough."""
        self._rows.extend(rows)
        if len(self._rows) >= self.flush_rows or \
                time.monotonic() - self._last >= self.flush_seconds:
            self.flush()

    def _array(self, name: str, values: list[Any]) -> pa.Array:
        t = self.types.get(name)
        try:
            arr = pa.array(values, type=t)
        except (pa.ArrowInvalid, pa.ArrowTypeError):  # mixed kinds (1 and "a"): as JSON text
            arr = pa.array([v if v is None or isinstance(v, str) else json.dumps(v)
                            for v in values], type=pa.string())
        if t is None and arr.type != pa.null():
            self.types[name] = arr.type
        return arr

    def flush(self) -> None:
        """Write the buffered rows as one part file (nothing when the buffer is empty)."""
        self._last = time.monotonic()
        if not self._rows:
            return
        rows, self._rows = self._rows, []
        table = pa.table({c: self._array(c, [r.get(c) for r in rows]) for c in self.columns})
        name = f"part-{self.run}-{self.n_parts:05d}.parquet"
        tmp = self.dir / f".{name}.tmp"
        pq.write_table(table, tmp)
        os.replace(tmp, self.dir / name)
        self.n_parts += 1
        self.n_rows += len(rows)


def unified_schema(schemas: Sequence[pa.Schema]) -> pa.Schema:
    """One schema for every part: nulls take the other parts' type, conflicts become text."""
    try:
        return pa.unify_schemas(list(schemas))
    except (pa.ArrowInvalid, pa.ArrowTypeError):
        fields: dict[str, pa.DataType] = {}
        for s in schemas:
            for f in s:
                old = fields.get(f.name)
                if old is None or old == pa.null():
                    fields[f.name] = f.type
                elif f.type not in (old, pa.null()):
                    fields[f.name] = pa.string()
        return pa.schema(list(fields.items()))


def _read_part(f: Path, schema: pa.Schema) -> pa.Table:
    t = pq.read_table(f)
    if t.schema.equals(schema):
        return t
    cols = [t.column(n).cast(schema.field(n).type) if n in t.column_names
            else pa.nulls(t.num_rows, schema.field(n).type) for n in schema.names]
    return pa.table(cols, schema=schema)


def read_results(out: str | os.PathLike[str], columns: Sequence[str] | None = None) -> pa.Table:
    """Every row of the output folder ``out`` as one table (part schemas unified)."""
    files = part_files(out)
    if not files:
        return pa.table({})
    schemas = [pq.read_schema(f) for f in files]
    schema = unified_schema(schemas)
    cols = list(columns) if columns is not None else None
    try:
        dataset = pads.dataset([str(f) for f in files], schema=schema, format="parquet")
        return dataset.to_table(columns=cols)
    except (pa.ArrowInvalid, pa.ArrowTypeError, pa.ArrowNotImplementedError):
        t = pa.concat_tables([_read_part(f, schema) for f in files])
        return t.select(cols) if cols is not None else t


def read_ids(out: str | os.PathLike[str]) -> set[str]:
    """The sample ids already in ``out``."""
    if not part_files(out):
        return set()
    return set(read_results(out, ["sample_id"]).column("sample_id").to_pylist())


def normalize(out: str | os.PathLike[str]) -> None:
    """Rewrite parts whose schema differs from the unified one (a column of nulls typed)."""
    files = part_files(out)
    if not files:
        return
    schemas = [pq.read_schema(f) for f in files]
    schema = unified_schema(schemas)
    for f, s in zip(files, schemas, strict=True):
        if not s.equals(schema):
            t = _read_part(f, schema)
            tmp = f.with_name(f".{f.name}.tmp")
            pq.write_table(t, tmp)
            os.replace(tmp, f)


def check_manifest(out: str | os.PathLike[str], manifest: Mapping[str, Any],
                   resume: bool) -> None:
    """Refuse an output folder that holds another sweep, or results without ``--resume``.

    Writes ``DIR/sweep.json`` (the sweep's hash, job, axes, outputs) for a new folder.
    """
    d = Path(out)
    if d.exists() and not d.is_dir():
        raise DesignError(f"--out {d}: exists and is not a folder; expected a folder or a "
                          "new name", field="out")
    m = d / MANIFEST
    has_parts = bool(part_files(d))
    if m.is_file():
        try:
            old = json.loads(m.read_text())
        except (OSError, ValueError):
            old = {}
        if old.get("spec_hash") != manifest["spec_hash"] and (has_parts or resume):
            raise DesignError(f"--out {d}: holds the results of a different sweep (another "
                              "sweep file, base design, axes, sampling or outputs); expected "
                              "its own folder", field="out")
    if has_parts and not resume:
        raise DesignError(f"--out {d}: already holds results of this sweep; expected --resume "
                          "(run the missing samples) or a new folder", field="out")
    d.mkdir(parents=True, exist_ok=True)
    tmp = d / f".{MANIFEST}.tmp"
    tmp.write_text(json.dumps(manifest, indent=2, sort_keys=True))
    os.replace(tmp, m)
