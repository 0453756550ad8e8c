"""Entry angle of attack from the lateral HASI piezo accelerations (SEED §3.2, HSDS v2.0).

At total angle of attack alpha the aerodynamic force has an axial part CA q S and a normal part CN q S,
so a_lateral / a_axial = CN(alpha) / CA(alpha) (AEDB, at the epoch's Knudsen number taken free-molecular
above Kn 10 and continuum below; the bridge is the AEDB's). alpha follows by inverting that ratio,
per 1 s mean. The smallest alpha the files can show is where the lateral signal equals the lateral
noise of a 1 s mean: reported at the files' sigma and at ten times better (the flight resolution,
SEED §3.2)."""
from __future__ import annotations

import numpy as np
import pandas as pd

from ..io.dataset import event_epochs
from ..vehicle.aero import load_aero_database


def _ratio_table(aero, kn=1e-3, mach=10.0):
    alphas = np.linspace(0.0, float(aero.aoa_grid_deg[-1]), 301)
    ratio = np.array([abs(aero.entry_coefficients(kn, mach, a)[1]) / aero.entry_coefficients(kn, mach, a)[0]
                      for a in alphas])
    return alphas, ratio


def retrieve_aoa(ds, out=None) -> dict:
    """Figures of the AoA retrieval: RMS of the retrieved alpha, the detectable alpha at the files'
    lateral sigma and at a tenth of it, and (when the truth has it) the RMS error against the truth."""
    ev = event_epochs(ds)
    d = ds.data
    x, y, z = (d.get(n) for n in ("HASI_XSERVO", "HASI_YPIEZO", "HASI_ZPIEZO"))
    if x is None or y is None or z is None:
        return {"available": False, "reason": "no lateral accelerations"}
    m = x.merge(y, on="et_s").merge(z, on="et_s", suffixes=("", "_z"))
    m = m[(m["et_s"] >= ev["entry_interface"]) & (m["et_s"] <= ev["t0"])]
    sec = np.floor(m["et_s"] - ev["entry_interface"]).astype(int)
    g = pd.DataFrame({"et_s": m["et_s"], "ax": m["value_x"], "ay": m["value_y"], "az": m["value"],
                      "sy": m["sigma_y"], "n": 1}).groupby(sec).agg(
        et_s=("et_s", "mean"), ax=("ax", "mean"), ay=("ay", "mean"), az=("az", "mean"), sy=("sy", "mean"), n=("n", "sum"))
    strong = g["ax"] > 10.0 * g["sy"] / np.sqrt(g["n"])
    g = g[strong]
    aero = load_aero_database()
    alphas, ratio = _ratio_table(aero)
    lat = np.hypot(g["ay"], g["az"])
    alpha = np.interp(lat / g["ax"], ratio, alphas)
    slope = ratio[10] / alphas[10]                        # d(CN/CA)/d alpha near 0 [1/deg]
    noise = g["sy"] / np.sqrt(g["n"])
    figures = {"available": True, "samples_1s": int(len(g)),
               "retrieved_aoa_rms_deg": float(np.sqrt(np.mean(alpha ** 2))) if len(g) else None,
               "detectable_aoa_deg_at_file_sigma": float(np.median(noise / (g["ax"] * slope))) if len(g) else None,
               "detectable_aoa_deg_at_tenth_sigma": float(np.median(0.1 * noise / (g["ax"] * slope))) if len(g) else None}
    tr = ds.truth
    if tr is not None and "aoa_deg" in tr:
        truth = np.interp(g["et_s"], tr["et_s"], tr["aoa_deg"])
        figures["truth_aoa_rms_deg"] = float(np.sqrt(np.mean(truth ** 2))) if len(g) else None
        figures["aoa_error_rms_deg"] = float(np.sqrt(np.mean((alpha - truth) ** 2))) if len(g) else None
    return figures
