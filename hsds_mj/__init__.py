"""hsds-mj: the Huygens Synthetic Dataset regenerator.

Scripted use::

    import hsds_mj
    result = hsds_mj.simulate(out="truth_dir")          # truth only, 3-DoF by default
    folder = hsds_mj.generate(out="hsds_out", seed=7)   # the whole dataset
    ds = hsds_mj.read_dataset(folder)

``import hsds_mj`` loads nothing heavy: each function below is imported from its module at first use
(PEP 562), so reading a dataset never loads MuJoCo, numba or matplotlib.

The house, top down: ``cli`` (the only face: argparse, flags, exit codes); the jobs ``pipeline``,
``campaign``, ``calibration``, ``reconstruction``, ``validation``, ``render``; the flights and sensors
``trajectory`` (3-DoF), ``flight6dof`` (MuJoCo), ``sensing``, and ``retrieval`` (what the validation and the
reconstruction both retrieve from measurements); the foundations ``environment`` (air, winds, frames, the
flight environment), ``vehicle``, ``surface``, ``physics`` (compiled kernels), ``scenario``, ``io``,
``constants``, ``errors``. Plots live in companion ``plots`` modules, imported when a plot is drawn.
"""
import importlib

from .version import __version__

#: The package's functions -> the module that defines each (relative to hsds_mj).
_HOMES = {"generate": "pipeline", "simulate": "pipeline", "simulate_samples": "pipeline",
          "load_scenario": "scenario", "scenario_with": "scenario", "read_dataset": "io.dataset",
          "touchdown": "flight6dof.touchdown", "calibrate": "calibration"}

__all__ = [*_HOMES, "__version__"]


def __getattr__(name):
    if name not in _HOMES:
        raise AttributeError(f"module 'hsds_mj' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{_HOMES[name]}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted({*globals(), *_HOMES})
