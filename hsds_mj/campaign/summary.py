"""Statistics of a finished campaign (``summary.json``, with its quick-look plots ``plots/`` drawn by
:mod:`.plots`); the landing-ellipse conventions are :data:`ELLIPSE_CONVENTIONS`."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd

from ..environment.frames import bodyfixed_to_latlonalt, enu_matrix, latlonalt_to_bodyfixed
from .store import OUTPUT_COLUMNS

SUMMARY_FILE = "summary.json"
PLOTS_DIR = "plots"
PERCENTILES = (1, 5, 50, 95, 99)
SIGMAS = (1, 2, 3)

ELLIPSE_CONVENTIONS = (
    "Landing ellipses on the local tangent plane (east, north, km) at the centre of the landing points "
    "(their mean direction, on the sphere of radius R_TITAN_M + surface elevation), from the sample "
    "covariance (ddof=1) of the points' east/north offsets. For n = 1, 2, 3: 'n_sigma' scales the "
    "semi-axes (square roots of the covariance eigenvalues) by n, the 1-D convention, which holds "
    "P = chi2_2.cdf(n^2) = 1 - exp(-n^2/2) = 39.3, 86.5, 98.9 % of a 2-D normal; 'containing' scales them "
    "by sqrt(chi2_2.ppf(P)) = 1.515, 2.486, 3.439 so that the ellipse holds the 1-D n-sigma probability "
    "P = 68.27, 95.45, 99.73 %. orientation_deg: azimuth of the major axis, degrees east of north, [0, 180).")


def _num(x):
    return float(x) if x is not None and math.isfinite(x) else None


def output_statistics(values: pd.Series) -> dict:
    """count, mean, std (ddof=1) and percentiles of one output column (nulls left out)."""
    v = values.dropna().to_numpy(dtype=float)
    stats = {"count": int(v.size), "mean": _num(v.mean()) if v.size else None,
             "std": _num(v.std(ddof=1)) if v.size > 1 else None}
    stats.update({f"p{p}": _num(np.percentile(v, p)) if v.size else None for p in PERCENTILES})
    return stats


def _tangent_frame(lat_deg, lon_deg, elevation_m):
    """(centre position, ENU rows) of the local tangent plane at the mean direction of the points."""
    p = latlonalt_to_bodyfixed(lat_deg, lon_deg, elevation_m)
    mean = p.mean(axis=0)
    lat0, lon0, _ = bodyfixed_to_latlonalt(mean)
    p0 = latlonalt_to_bodyfixed(lat0, lon0, elevation_m)
    return p, p0, enu_matrix(lat0, lon0)


def landing_ellipses(lat_deg, lon_deg, elevation_m: float = 0.0) -> dict | None:
    """Landing ellipses of the points (:data:`ELLIPSE_CONVENTIONS`); None with fewer than three points."""
    lat_deg, lon_deg = np.asarray(lat_deg, dtype=float), np.asarray(lon_deg, dtype=float)
    if lat_deg.size < 3:
        return None
    p, p0, enu = _tangent_frame(lat_deg, lon_deg, elevation_m)
    en_km = (p - p0) @ enu[:2].T / 1e3
    cov = np.cov(en_km.T, ddof=1)
    eig, vec = np.linalg.eigh(cov)
    major = vec[:, 1]
    orientation = float(np.degrees(np.arctan2(major[0], major[1])) % 180.0)
    a1, b1 = float(np.sqrt(max(eig[1], 0.0))), float(np.sqrt(max(eig[0], 0.0)))
    from scipy.stats import chi2
    lat0, lon0, _ = bodyfixed_to_latlonalt(p0)
    ellipses = []
    for n in SIGMAS:
        p_inside = float(chi2.cdf(n * n, 2))
        p_1d = math.erf(n / math.sqrt(2.0))
        for convention, scale, prob in (("n_sigma", float(n), p_inside),
                                        ("containing", float(np.sqrt(chi2.ppf(p_1d, 2))), p_1d)):
            ellipses.append({"sigma": n, "convention": convention, "scale": scale, "probability": prob,
                             "semi_major_km": scale * a1, "semi_minor_km": scale * b1,
                             "orientation_deg": orientation})
    return {"centre_latitude_deg": float(lat0), "centre_longitude_deg": float(lon0),
            "radius_km": float(np.linalg.norm(p0)) / 1e3, "points": int(lat_deg.size),
            "covariance_east_north_km2": cov.tolist(), "ellipses": ellipses}


def ellipse_outline(ellipse: dict, centre_lat, centre_lon, elevation_m: float = 0.0, n: int = 181):
    """(latitudes, longitudes) in degrees of one ellipse of :func:`landing_ellipses` on the sphere."""
    az = np.radians(ellipse["orientation_deg"])
    major, minor = np.array([np.sin(az), np.cos(az)]), np.array([np.cos(az), -np.sin(az)])
    t = np.linspace(0.0, 2.0 * np.pi, n)
    en = 1e3 * (np.outer(np.cos(t), ellipse["semi_major_km"] * major)
                + np.outer(np.sin(t), ellipse["semi_minor_km"] * minor))
    p0 = latlonalt_to_bodyfixed(centre_lat, centre_lon, elevation_m)
    enu = enu_matrix(centre_lat, centre_lon)
    r = np.linalg.norm(p0)
    up = np.sqrt(np.maximum(r * r - (en ** 2).sum(axis=1), 0.0))
    lat, lon, _ = bodyfixed_to_latlonalt(en @ enu[:2] + np.outer(up, enu[2]))
    return lat, lon


def summarize(runs: pd.DataFrame, elevation_m: float = 0.0) -> dict:
    """The campaign statistics of the runs table (outputs of the runs with status 'ok')."""
    ok = runs[runs["status"] == "ok"]
    return {"runs": int(len(runs)), "ok": int(len(ok)), "failed": int(len(runs) - len(ok)),
            "failed_runs": [int(k) for k in runs.loc[runs["status"] != "ok", "run"]],
            "outputs": {c: output_statistics(ok[c]) for c in OUTPUT_COLUMNS},
            "landing_ellipse": landing_ellipses(ok["landing_latitude_deg"].dropna(),
                                                ok["landing_longitude_deg"].dropna(), elevation_m),
            "ellipse_conventions": ELLIPSE_CONVENTIONS}


def write_summary(out: Path, runs: pd.DataFrame, elevation_m: float = 0.0, nominal_fpa_deg: float = 0.0) -> dict:
    """Write ``summary.json`` and ``plots/*.png`` of the campaign folder ``out``; return the summary."""
    summary = summarize(runs, elevation_m)
    (out / SUMMARY_FILE).write_text(json.dumps(summary, indent=1) + "\n")
    from .plots import plot_campaign
    plot_campaign(out / PLOTS_DIR, runs[runs["status"] == "ok"], summary, elevation_m, nominal_fpa_deg)
    return summary
