"""Plots of the atmosphere models (the companion of :mod:`hsds_mj.environment.atmosphere`, which never
imports matplotlib): ``hsds atmosphere --plot``."""
from __future__ import annotations

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure


def plot_atmosphere(df, path) -> None:
    """PNG quick-look of an atmosphere_dataframe: T, P, rho (log) and sound speed against altitude."""
    fig = Figure(figsize=(12, 5), layout="constrained")
    FigureCanvasAgg(fig)
    z_km = df["altitude_m"] / 1e3
    panels = (("temperature_k", "temperature [K]", False), ("pressure_pa", "pressure [Pa]", True),
              ("density_kg_m3", "density [kg/m$^3$]", True), ("speed_of_sound_m_s", "sound speed [m/s]", False))
    for i, (col, label, log) in enumerate(panels):
        ax = fig.add_subplot(1, 4, i + 1)
        ax.plot(df[col], z_km)
        if log:
            ax.set_xscale("log")
        ax.set_xlabel(label)
        ax.grid(True, alpha=0.3)
        if i == 0:
            ax.set_ylabel("altitude [km]")
    fig.savefig(path, dpi=100)
