"""The campaign folder on disk: ``campaign.json`` (what was run), one Parquet part file per finished run
in ``parts/`` while the campaign goes, and ``runs.parquet`` (all runs, sorted by run index) at the end.

Every file is written to a hidden temporary name and renamed into place, so a crash at any moment
leaves only whole files: the finished runs are always readable with :func:`load_runs`.
"""
from __future__ import annotations

import json
import numbers
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from ..errors import InputError
from ..io.files import write_atomic

CAMPAIGN_FILE = "campaign.json"
RUNS_FILE = "runs.parquet"
PARTS_DIR = "parts"

#: The headline figures of each run (the dataset contract's summary keys that do not depend on the
#: machine), in column order.
OUTPUT_COLUMNS = ("t0_after_interface_s", "t0_altitude_m", "peak_axial_decel_m_s2",
                  "peak_axial_decel_altitude_m", "descent_duration_s", "impact_speed_m_s",
                  "impact_peak_decel_m_s2", "penetration_m", "landing_latitude_deg", "landing_longitude_deg",
                  "zonal_drift_km")


def _arrow_type(value) -> pa.DataType:
    if isinstance(value, (bool, np.bool_)):
        return pa.bool_()
    if isinstance(value, numbers.Integral):
        return pa.int64()
    return pa.float64() if isinstance(value, numbers.Real) else pa.string()


def input_column(key: str) -> str:
    """The column of a dotted scenario override: 'entry.fpa_deg' -> 'entry_fpa_deg'."""
    return key.replace(".", "_")


def run_schema(overrides: dict) -> pa.Schema:
    """The table schema for runs whose drawn overrides look like ``overrides`` (keys and value types)."""
    inputs = [pa.field(input_column(k), _arrow_type(v)) for k, v in overrides.items()]
    outputs = [pa.field(c, pa.float64()) for c in OUTPUT_COLUMNS]
    return pa.schema([pa.field("run", pa.int64(), nullable=False), *inputs, *outputs,
                      pa.field("status", pa.string(), nullable=False), pa.field("error", pa.string())])


def _part_path(out: Path, k: int) -> Path:
    return out / PARTS_DIR / f"run_{k:05d}.parquet"


def write_part(out: Path, row: dict, schema: pa.Schema) -> Path:
    """Store one finished run (a dict with every column of ``schema``) as its own part file."""
    table = pa.Table.from_pylist([row], schema=schema)
    (out / PARTS_DIR).mkdir(exist_ok=True)
    return write_atomic(_part_path(out, row["run"]), lambda p: pq.write_table(table, p))


def _part_files(out: Path) -> dict[int, Path]:
    return {int(p.stem.removeprefix("run_")): p for p in sorted((out / PARTS_DIR).glob("run_*.parquet"))}


def _tables(out: Path) -> list[pa.Table]:
    """The consolidated table (if any) and the part files of runs it does not hold yet."""
    main = out / RUNS_FILE
    tables = [pq.read_table(main)] if main.exists() else []
    have = set(tables[0]["run"].to_pylist()) if tables else set()
    return tables + [pq.read_table(p) for k, p in _part_files(out).items() if k not in have]


def finished_runs(out: Path) -> set[int]:
    """Run indices already stored (consolidated or as part files)."""
    main = out / RUNS_FILE
    done = set(pq.read_table(main, columns=["run"])["run"].to_pylist()) if main.exists() else set()
    return done | set(_part_files(out))


def consolidate(out: Path, schema: pa.Schema) -> Path:
    """Merge the part files into ``runs.parquet`` (sorted by run index, one row group), then remove them."""
    tables = _tables(out)
    table = (pa.concat_tables(tables) if tables else schema.empty_table()).sort_by("run").combine_chunks()
    path = write_atomic(out / RUNS_FILE, lambda p: pq.write_table(table, p))
    for p in _part_files(out).values():
        p.unlink()
    if (out / PARTS_DIR).is_dir() and not any((out / PARTS_DIR).iterdir()):
        (out / PARTS_DIR).rmdir()
    return path


def load_runs(out) -> pd.DataFrame:
    """Every stored run of the campaign folder ``out``, finished or interrupted, sorted by run index."""
    tables = _tables(Path(out))
    if not tables:
        return pd.DataFrame(columns=["run", *OUTPUT_COLUMNS, "status", "error"])
    return pa.concat_tables(tables).sort_by("run").to_pandas()


def write_campaign_file(out: Path, record: dict) -> Path:
    """Write ``campaign.json``."""
    return write_atomic(out / CAMPAIGN_FILE, lambda p: p.write_text(json.dumps(record, indent=1) + "\n"))


def read_campaign_file(out: Path) -> dict:
    """Read ``campaign.json`` (InputError naming it if it is missing, unreadable or no campaign record)."""
    path = Path(out) / CAMPAIGN_FILE
    try:
        record = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise InputError(path, "<file>", str(exc), "the campaign.json of a campaign folder") from None
    if not isinstance(record, dict) or not all(k in record for k in ("runs", "scenario", "datasets", "dof")):
        raise InputError(path, "<file>", type(record).__name__, "the campaign.json of a campaign folder")
    return record
