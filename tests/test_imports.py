"""Imports cost only what they use: the package, reading a dataset and validating one load neither MuJoCo
nor numba nor matplotlib (each checked in a fresh interpreter)."""
import json
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

import hsds_mj
from hsds_mj.io.dataset import write_dataset

HEAVY = ("mujoco", "numba", "matplotlib")


def _loaded(code: str, *names) -> list[str]:
    """The modules among ``names`` in sys.modules after running ``code`` in a fresh interpreter."""
    probe = f"{code}\nimport json, sys\nprint(json.dumps([m for m in {list(names)!r} if m in sys.modules]))"
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    return json.loads(done.stdout.splitlines()[-1])


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    """A small dataset folder: truth (CSV and one Parquet table), events, one parameter file."""
    t = np.arange(20.0)
    truth = pd.DataFrame({"et_s": 1.6e8 + t, "time_from_t0_s": t, "altitude_m": 1e3 - 50.0 * t})
    events = pd.DataFrame({"event": ["t0", "impact"], "et_s": [1.6e8, 1.6e8 + 19.0],
                           "time_from_t0_s": [0.0, 19.0], "altitude_m": [1e3, 50.0]})
    data = {"HASI_PPI_CORR": pd.DataFrame({"et_s": 1.6e8 + t, "value": 1e3 + t, "sigma": 1.0,
                                           "flag1": np.ones(20, np.int64), "flag2": np.zeros(20, np.int64)})}
    return write_dataset(tmp_path_factory.mktemp("imports") / "ds", truth=truth, events=events,
                         summary={"dof": 3}, data=data, scenario_dict={"scenario": {"name": "imports"}},
                         seeds={"master_seed": 1}, plots=False, truth_extra={"loads": truth})


def test_import_hsds_mj_loads_nothing_heavy():
    assert _loaded("import hsds_mj", *HEAVY, "scipy.signal", "pandas") == []


def test_reading_a_dataset_loads_neither_mujoco_numba_nor_matplotlib(folder):
    code = f"import hsds_mj, hsds_mj.io\nds = hsds_mj.read_dataset({str(folder)!r})\nassert len(ds.data) == 1"
    assert _loaded(code, *HEAVY) == []


@pytest.mark.parametrize("module", ["hsds_mj.io.dataset", "hsds_mj.sensing", "hsds_mj.validation", "hsds_mj.cli"])
def test_readers_and_the_cli_load_neither_mujoco_nor_numba(module):
    assert _loaded(f"import {module}", *HEAVY) == []


def test_the_package_functions_are_the_modules_own():
    from hsds_mj import io, pipeline
    from hsds_mj.io import dataset
    assert hsds_mj.generate is pipeline.generate and hsds_mj.read_dataset is dataset.read_dataset
    assert io is sys.modules["hsds_mj.io"] and set(hsds_mj.__all__) <= set(dir(hsds_mj))
    with pytest.raises(AttributeError):
        hsds_mj.no_such_function  # noqa: B018
