"""Plots of the surface tools (the companion of :mod:`hsds_mj.surface.tune`, which never imports
matplotlib): ``hsds tune-impact --plot``."""
from __future__ import annotations

from pathlib import Path

from hsds_mj.constants import G0_M_S2
from hsds_mj.surface.tune import TuneResult


def plot_fit(result: TuneResult, path) -> Path:
    """Save an overlay of target and fit (in g0, against time from contact) with the residuals."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    tgt = result.target
    fig, (ax, axr) = plt.subplots(2, 1, sharex=True, figsize=(8, 6), gridspec_kw={"height_ratios": [3, 1]})
    ax.plot(tgt.time_s * 1e3, tgt.decel_m_s2 / G0_M_S2, ".", ms=2, color="0.5", label="target")
    ax.plot(result.model_time_s * 1e3, result.model_decel_m_s2 / G0_M_S2, "-", color="C3",
            label=f"fit ({result.surface})")
    ax.set_xlim(tgt.time_s.min() * 1e3, tgt.time_s.max() * 1e3)
    ax.set_ylabel("deceleration [g0]")
    ax.legend()
    text = "\n".join(f"{nm} = {result.values[nm]:.4g} ± {result.std_errors[nm]:.2g} ({result.status[nm]})"
                     for nm in result.names)
    ax.text(0.98, 0.95, text, transform=ax.transAxes, ha="right", va="top", fontsize=7)
    axr.plot(tgt.time_s * 1e3, (tgt.decel_m_s2 - tgt.fit_m_s2) / G0_M_S2, ".", ms=2, color="C0")
    axr.axhline(0.0, color="k", lw=0.5)
    axr.set_xlabel("time from contact [ms]")
    axr.set_ylabel("residual [g0]")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
