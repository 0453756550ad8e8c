"""hsds-mj: the Huygens Synthetic Dataset regenerator.

Scripted use::

    import hsds_mj
    result = hsds_mj.simulate(out="truth_dir")          # truth only, 3-DoF by default
    folder = hsds_mj.generate(out="hsds_out", seed=7)   # the whole dataset
    ds = hsds_mj.read_dataset(folder)
"""
__version__ = "0.1.0"

from .pipeline import generate, simulate, simulate_samples  # noqa: E402
from .scenario import load_scenario, scenario_with  # noqa: E402

__all__ = ["generate", "simulate", "simulate_samples", "load_scenario", "scenario_with", "read_dataset",
           "touchdown", "calibrate", "__version__"]


def read_dataset(path):
    """Read a dataset folder (ours, or real archive .DAT files) into pandas objects."""
    from .io.dataset import read_dataset as _read
    return _read(path)


def touchdown(scenario=None, **kwargs):
    """Drop the descent module alone onto a surface (6-DoF) and compare its landing with the real one;
    see hsds_mj.flight6dof.touchdown.touchdown for the keywords (surface, params, drift_m_s, ...)."""
    from .flight6dof.touchdown import touchdown as _touchdown
    return _touchdown(scenario, **kwargs)


def calibrate(scenario=None, **kwargs):
    """Fit scenario keys to measured targets on the 3-DoF (targets=, fit=, out=, bounds=, ...); see
    hsds_mj.calibration.fit.calibrate."""
    from .calibration import calibrate as _calibrate
    return _calibrate(scenario, **kwargs)
