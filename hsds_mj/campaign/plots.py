"""Quick-look plots of a finished campaign (the companion of :mod:`.summary`, which never imports
matplotlib): ``plots/`` of the campaign folder."""
from __future__ import annotations

import math
from pathlib import Path

import pandas as pd
from matplotlib.figure import Figure

from .store import OUTPUT_COLUMNS
from .summary import ellipse_outline


def plot_campaign(folder: Path, ok: pd.DataFrame, summary: dict, elevation_m: float, nominal_fpa_deg: float):
    """landing_dispersion.png, output_histograms.png and t0_altitude_vs_fpa.png."""
    folder.mkdir(parents=True, exist_ok=True)
    fig = Figure(figsize=(8, 5.5), layout="constrained")
    ax = fig.add_subplot()
    lat, lon = ok["landing_latitude_deg"], ok["landing_longitude_deg"]
    ax.plot(lon, lat, ".", ms=4, color="0.3", label=f"{len(ok)} landing points")
    ell = summary["landing_ellipse"]
    if ell:
        c_lat, c_lon = ell["centre_latitude_deg"], ell["centre_longitude_deg"]
        for e in (e for e in ell["ellipses"] if e["convention"] == "n_sigma"):
            el_lat, el_lon = ellipse_outline(e, c_lat, c_lon, elevation_m)
            ax.plot(el_lon, el_lat, lw=1.2, label=f"{e['sigma']} sigma: {e['semi_major_km']:.1f} x "
                                                   f"{e['semi_minor_km']:.1f} km ({100 * e['probability']:.1f} %)")
        ax.plot([c_lon], [c_lat], "k+", ms=10)
        ax.set_aspect(1.0 / max(math.cos(math.radians(c_lat)), 1e-3), adjustable="datalim")
    ax.set(xlabel="east longitude [deg]", ylabel="latitude [deg]", title="Landing dispersion")
    ax.legend(fontsize=8, loc="best", framealpha=0.8)
    fig.savefig(folder / "landing_dispersion.png", dpi=110)

    cols = [c for c in OUTPUT_COLUMNS if ok[c].notna().any()]
    ncol = 3
    fig = Figure(figsize=(4 * ncol, 3 * max(1, math.ceil(len(cols) / ncol))))
    for i, c in enumerate(cols):
        ax = fig.add_subplot(math.ceil(len(cols) / ncol), ncol, i + 1)
        ax.hist(ok[c].dropna(), bins="auto", color="tab:blue")
        ax.set_title(c, fontsize=9)
    fig.tight_layout()
    fig.savefig(folder / "output_histograms.png", dpi=90)

    fig = Figure(figsize=(6, 4.5))
    ax = fig.add_subplot()
    fpa = ok["entry_fpa_deg"] if "entry_fpa_deg" in ok else pd.Series(nominal_fpa_deg, index=ok.index)
    ax.plot(fpa, ok["t0_altitude_m"] / 1e3, "o", ms=3)
    ax.set(xlabel="entry flight-path angle [deg]", ylabel="t0 altitude [km]", title="t0 altitude against entry FPA")
    fig.tight_layout()
    fig.savefig(folder / "t0_altitude_vs_fpa.png", dpi=110)
