"""What a long job tells its user on stderr: one line per stage (flight, sensors, files, plots) with its
time, tqdm bars inside a stage on a terminal only, and a closing table of the headline figures, where
the files are and how long each stage took (README, "First run")."""
from __future__ import annotations

import math
import sys
import time
from contextlib import contextmanager
from pathlib import Path


def _num(summary: dict, key: str):
    v = summary.get(key)
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) else None


def _folder_size(path: Path) -> tuple[int, int]:
    files = [p for p in path.rglob("*") if p.is_file()]
    return len(files), sum(p.stat().st_size for p in files)


def headline_table(summary: dict) -> list[tuple[str, str]]:
    """(label, text) rows of the headline figures of a flight's summary ('n/a' where one is missing)."""
    g = {k: _num(summary, k) for k in ("t0_after_interface_s", "t0_altitude_m", "peak_axial_decel_m_s2",
                                       "peak_axial_decel_altitude_m", "descent_duration_s", "impact_speed_m_s",
                                       "landing_latitude_deg", "landing_longitude_deg")}

    def row(label, keys, text):
        return label, text(*(g[k] for k in keys)) if all(g[k] is not None for k in keys) else "n/a"
    return [
        row("t0", ("t0_after_interface_s", "t0_altitude_m"), lambda t, z: f"{t:.2f} s after the interface, at "
                                                                          f"{z / 1e3:.1f} km"),
        row("peak deceleration", ("peak_axial_decel_m_s2", "peak_axial_decel_altitude_m"),
            lambda a, z: f"{a:.1f} m/s² at {z / 1e3:.0f} km"),
        row("descent", ("descent_duration_s",),
            lambda d: f"{d:.0f} s ({int(d // 3600)} h {int(d % 3600 // 60):02d} min), t0 to impact"),
        row("impact speed", ("impact_speed_m_s",), lambda v: f"{v:.2f} m/s"),
        row("landing point", ("landing_latitude_deg", "landing_longitude_deg"),
            lambda la, lo: f"{abs(la):.2f}° {'S' if la < 0 else 'N'}, {lo % 360:.2f}° E"),
    ]


class Stages:
    """Times the stages of a job and, when ``enabled``, reports them on ``stream`` (default stderr):
    ``with stages("flight", "3-DoF"): ...`` prints the stage when it starts and its time when it ends.
    ``bars``: whether tqdm bars may be shown inside a stage (enabled and on a terminal)."""

    def __init__(self, enabled: bool, stream=None):
        self.enabled, self.stream = bool(enabled), stream or sys.stderr
        self.bars = self.enabled and getattr(self.stream, "isatty", lambda: False)()
        self.times: dict[str, float] = {}
        self._start = time.perf_counter()
        self._open = False

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self._open and self.enabled:
            print(file=self.stream, flush=True)
        return False

    def _say(self, text, end="\n"):
        if self.enabled:
            print(text, end=end, file=self.stream, flush=True)

    @contextmanager
    def __call__(self, name: str, detail: str = ""):
        """Time the stage ``name`` (repeated stages add up); ``detail`` is shown beside it."""
        first = name not in self.times
        if first:
            self._say(f"hsds: {name:<8s}" + (f" {detail}" if detail else "") + " ...", end="\n" if self.bars else "")
            self._open = not self.bars
        start = time.perf_counter()
        yield
        dt = time.perf_counter() - start
        self.times[name] = self.times.get(name, 0.0) + dt
        if first:
            self._say(f" {dt:.1f} s" if self._open else f"hsds: {name:8s} done in {dt:.1f} s")
            self._open = False

    def report(self, summary: dict, out=None) -> None:
        """The closing table: headline figures of ``summary``, the output folder, each stage's time."""
        if not self.enabled:
            return
        rows = headline_table(summary)
        if out is not None:
            n, size = _folder_size(Path(out))
            rows.append(("files", f"{Path(out).resolve()}  ({n} files, {size / 1e6:.1f} MB)"))
        total = time.perf_counter() - self._start
        rows.append(("time", ", ".join(f"{k} {v:.1f} s" for k, v in self.times.items()) + f"; total {total:.1f} s"))
        width = max(len(label) for label, _ in rows)
        self._say("")
        for label, text in rows:
            self._say(f"  {label:{width}s}  {text}")
