"""Start-up (issue 12, item 4): ``import vibrosync`` and the CLI load only what a command
needs.  Each check runs a fresh interpreter and looks at *which* modules it imported,
never at how long it took (benchmarks/bench_startup.py measures the time)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

HEAVY = ("numba", "scipy", "xarray", "pandas", "matplotlib", "dask", "distributed", "panel",
         "bokeh", "zarr", "sympy")

_PROBE = """
import json, sys
{body}
print(json.dumps(sorted(m for m in {heavy!r} if m in sys.modules)))
"""

_CLI = """
from vibrosync.cli import main
sys.argv = ["vibrosync", *{args!r}]
try:
    main()
except SystemExit as exc:
    assert not exc.code, exc.code
"""


def _heavy_after(body: str, also: tuple[str, ...] = ()) -> set[str]:
    """The modules of HEAVY (and ``also``) that ``body`` imports in a fresh interpreter."""
    code = _PROBE.format(body=body, heavy=HEAVY + ("dask.array", "scipy.optimize",
                                                   "scipy.spatial", "scipy.integrate", *also))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    return set(json.loads(out.stdout.strip().splitlines()[-1]))


def test_import_vibrosync_loads_nothing_heavy():
    assert _heavy_after("import vibrosync") == set()


def test_every_public_name_imports_by_name():
    import vibrosync

    for name in vibrosync.__all__:
        exec(f"from vibrosync import {name}", {})  # noqa: S102 - the names of __all__


@pytest.mark.parametrize("args", [
    ["--help"],
    ["params", "--preset", "fig9", "--json"],
    ["sync", "--preset", "fig8", "--json"],
    ["modes", "--preset", "fig8", "--json"],
    ["simulate", "--help"],
    ["sweep", "--help"],
    ["lock-range", "--help"],
])
def test_closed_form_commands_and_help_load_nothing_heavy(args):
    assert _heavy_after(_CLI.format(args=args)) == set()


def test_simulate_command_loads_the_simulator_only():
    got = _heavy_after(_CLI.format(args=["simulate", "--preset", "fig8", "--t-end", "0.05",
                                         "--json"]), also=("rich",))
    assert "numba" in got  # the compiled stepper (Numba itself imports scipy and its BLAS)
    # the motors' operating points use vibrosync's own brentq, not scipy.optimize; the
    # digest reads the NumPy samples, so the Dataset (xarray, pandas) is never built; no
    # progress bar (Rich) when stderr is not a terminal; no plotting, no distributed
    # computing, no web app
    assert not got & {"scipy.optimize", "scipy.spatial", "scipy.integrate", "xarray",
                      "pandas", "rich", "matplotlib", "dask", "distributed", "panel", "bokeh",
                      "zarr", "sympy"}


def test_simulate_command_with_d_q_motors_loads_no_root_finder_of_scipy():
    got = _heavy_after(_CLI.format(args=["simulate", "--preset", "fig9", "--motor", "dq",
                                         "--t-end", "0.05", "--json"]))
    assert not got & {"scipy.optimize", "xarray", "pandas"}


def test_simulate_command_writing_netcdf_builds_the_dataset(tmp_path):
    out = tmp_path / "run.nc"
    got = _heavy_after(_CLI.format(args=["simulate", "--preset", "fig8", "--t-end", "0.05",
                                         "--json", "--out", str(out)]))
    assert {"xarray", "pandas"} <= got and out.stat().st_size > 0
    assert "scipy.optimize" not in got
