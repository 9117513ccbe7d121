"""Bad input and faults through the real command line (issue: nothing crashes, nothing is
silently wrong, nothing half-written).

The catalogue below runs each case as a subprocess of ``python -m vibrosync.cli`` (the
code under test, through ``PYTHONPATH``) and checks: the exit code (2 bad input, 1 a run
that failed, 130 Ctrl-C), exactly one line on stderr containing the expected text, no
traceback, and no temporary or half-written file left behind.  File faults use tmpfs
mounts made by the test (a full disk, a read-only file system); they need root and are
skipped with the reason where the OS refuses.  The cases run concurrently (each one
mostly waits for interpreter start-up) so the module stays fast.
"""

from __future__ import annotations

import concurrent.futures as cf
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import pytest

import vibrosync

SRC = Path(vibrosync.__file__).resolve().parents[1]


# ====================================================================== the catalogue


@dataclass(frozen=True)
class Case:
    """One bad input or fault.  ``{tmp}`` in argv is the case's own folder, ``{mnt}`` a
    tmpfs mounted there for the case (``mount``: ``"ro"`` read-only, ``"full:SIZE"`` a
    file system of SIZE bytes)."""

    id: str
    argv: tuple[str, ...]
    code: int
    fragment: str
    setup: Callable[[Path], None] | None = None
    mount: str | None = None
    #: paths (relative to the case folder) that must not exist afterwards
    absent: tuple[str, ...] = ()
    #: paths whose content the setup wrote and the failed run must leave as it was
    unchanged: tuple[str, ...] = ()
    #: send SIGINT this many seconds after ``interrupt_when`` holds (or after start)
    interrupt_after: float | None = None
    interrupt_when: str | None = None  # a path (relative) whose existence arms the timer
    #: remount the tmpfs read-only after the setup (files written, then the disk locked)
    remount_ro: bool = False
    timeout: float = 180.0


def _write(name: str, content: str | bytes) -> Callable[[Path], None]:
    def setup(tmp: Path) -> None:
        path = tmp / name
        path.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content, encoding="utf-8")

    return setup


def _store(tmp: Path) -> None:
    """A small closed-form sweep store ``s.zarr`` over kpsi1 (3 points)."""
    from vibrosync import preset
    from vibrosync.sweep import Grid, sweep

    sweep(preset("fig8"), Grid({"kpsi1": [2e4, 5e4, 8e4]}), quantity="H1", store=tmp / "s.zarr")


def _store_in_mount(tmp: Path) -> None:
    from vibrosync import preset
    from vibrosync.sweep import Grid, sweep

    sweep(preset("fig8"), Grid({"kpsi1": [2e4, 5e4, 8e4]}), quantity="H1",
          store=tmp / "mnt" / "s.zarr")


def _not_a_store(tmp: Path) -> None:
    (tmp / "s.zarr").mkdir()
    (tmp / "s.zarr" / "notes.txt").write_text("mine\n")


C = Case
F = "{tmp}/p.toml"
SIM = ("simulate", "--t-end", "0.5")
SWEEP_Q = ("sweep", "--quantity", "H1", "--store", "{tmp}/s.zarr")
SWEEP_S = ("sweep", "--axis", "kpsi1=3e4:8e4:2", "--simulate", "--t-end", "0.5",
           "--store", "{tmp}/s.zarr")
LONG_EXPRESSION = "1+" * 60 + "1"

CASES: tuple[Case, ...] = (
    # -- params: values, names, expressions --------------------------------------------
    C("set-unknown-name", ("params", "--set", "bta1=1"), 2,
      "unknown parameter 'bta1'; did you mean 'beta1'"),
    C("set-negative-mass", ("params", "--set", "M1=-3"), 2, "M1 = -3.0: must be > 0 (unit: kg)"),
    C("set-nan", ("params", "--set", "M1=nan"), 2, "cannot read 'nan'"),
    C("set-inf", ("params", "--set", "M1=inf"), 2, "cannot read 'inf'"),
    C("set-overflowing-literal", ("params", "--set", "M1=1e400"), 2,
      "the result inf is not finite"),
    C("set-overflowing-power", ("params", "--set", "M1=9**9**9**9"), 2, "cannot read '9**9**9**9'"),
    C("set-division-by-zero", ("params", "--set", "M1=1/0"), 2, "cannot read '1/0'"),
    C("set-code-in-value", ("params", "--set", "M1=__import__('os').getpid()"), 2,
      "cannot read \"__import__('os').getpid()\""),
    C("set-expression-too-long", ("params", "--set", f"M1={LONG_EXPRESSION}"), 2,
      "121 characters, at most 100 allowed"),
    C("set-without-equals", ("params", "--set", "M1"), 2, "--set expects NAME=VALUE"),
    C("set-empty-value", ("params", "--set", "M1="), 2, "M1 = '': cannot read ''"),
    C("set-fractional-n", ("params", "--set", "n=2.5"), 2, "n = 2.5: must be a positive integer"),
    C("set-negative-damping", ("params", "--set", "fy1=-1"), 2,
      "fy1 = -1.0: must be >= 0 (unit: N*s/m)"),
    C("unknown-preset", ("params", "--preset", "fig10"), 2, "unknown preset 'fig10'"),
    C("unknown-option", ("params", "--sett", "M1=1"), 2, "No such option: --sett"),
    C("unknown-command", ("paramz",), 2, "No such command 'paramz'"),
    # -- parameter files ---------------------------------------------------------------
    C("config-missing", ("params", "--config", "{tmp}/missing.toml"), 2,
      "cannot read parameter file"),
    C("config-is-a-folder", ("params", "--config", "{tmp}"), 2, "Is a directory"),
    C("config-not-utf8", ("params", "--config", F), 2, "p.toml': not UTF-8 text",
      setup=_write("p.toml", b"M2 = 90.0\n# \xff\xfe\n")),
    C("config-broken-toml", ("params", "--config", F), 2, "not valid TOML",
      setup=_write("p.toml", "M2 = = 3\n")),
    C("config-string-value", ("params", "--config", F), 2,
      "M2 = 'ninety': expected a number (unit: kg)", setup=_write("p.toml", 'M2 = "ninety"\n')),
    C("config-bool-value", ("params", "--config", F), 2,
      "M2 = True: expected a number (unit: kg)", setup=_write("p.toml", "M2 = true\n")),
    C("config-list-of-strings", ("params", "--config", F), 2,
      "expected a number or a list of numbers", setup=_write("p.toml", 'M2 = ["a"]\n')),
    C("config-unknown-key", ("sync", "--config", F), 2, "unknown parameter 'kpsi'",
      setup=_write("p.toml", "kpsi = 5e4\n")),
    C("config-out-of-range", ("params", "--config", F), 2, "M1 = -1.0: must be > 0 (unit: kg)",
      setup=_write("p.toml", "M1 = -1\n")),
    C("config-unknown-preset", ("params", "--config", F), 2, "unknown preset 'fig99'",
      setup=_write("p.toml", 'preset = "fig99"\n')),
    C("config-preset-not-a-string", ("params", "--config", F), 2,
      "preset = 5: expected a preset name string", setup=_write("p.toml", "preset = 5\n")),
    C("config-preset-conflicts-with-option", ("params", "--preset", "fig8", "--config", F), 2,
      "--preset fig8 conflicts with preset = 'fig9'", setup=_write("p.toml", 'preset = "fig9"\n')),
    C("config-array-in-a-scalar-command", ("modes", "--config", F), 2,
      "this command needs scalar parameters", setup=_write("p.toml", "M2 = [90.0, 100.0]\n")),
    # -- the simulator's physical limits, in every command -----------------------------
    C("modes-ib-lighter-than-its-exciters", ("modes", "--set", "M2=5"), 2,
      "M2 = 5.0: must exceed mo1 + mo2 = 6.0"),
    C("response-ib-lighter-than-its-exciters", ("response", "--set", "mo1=1e6"), 2,
      "must exceed mo1 + mo2 = 2000000.0"),
    C("sync-ib-lighter-than-its-exciters", ("sync", "--set", "mo1=1e6"), 2,
      "must exceed mo1 + mo2 = 2000000.0"),
    C("simulate-ib-lighter-than-its-exciters", (*SIM, "--set", "mo1=1e6"), 2,
      "must exceed mo1 + mo2 = 2000000.0"),
    C("sweep-base-set-ib-lighter-than-its-exciters",
      (*SWEEP_Q, "--axis", "kpsi1=2e4,3e4", "--set", "M2=5"), 2,
      "M2 = 5.0: must exceed mo1 + mo2 = 6.0", absent=("s.zarr",)),
    C("lock-range-ib-lighter-than-its-exciters", ("lock-range", "--set", "mo1=1e6"), 2,
      "must exceed mo1 + mo2 = 2000000.0"),
    C("response-zero-speed", ("response", "--set", "wm=0"), 2,
      "wm = 0.0: must be > 0 (unit: rad/s)"),
    C("response-unknown-convention", ("response", "--convention", "nope"), 2,
      "Invalid value for '--convention'"),
    C("sync-frequency-ratio-2", ("sync", "--set", "n=2"), 2, "derived for n = 3 only"),
    # -- simulate ----------------------------------------------------------------------
    C("simulate-t-end-negative", ("simulate", "--t-end", "-1"), 2,
      "--t-end = -1.0: must be finite and > 0 (unit: s)"),
    C("simulate-t-end-nan", ("simulate", "--t-end", "nan"), 2, "--t-end = nan: must be finite"),
    C("simulate-t-end-inf", ("simulate", "--t-end", "inf"), 2, "--t-end = inf: must be finite"),
    C("simulate-t-end-not-a-number", ("simulate", "--t-end", "abc"), 2,
      "Invalid value for '--t-end'"),
    C("simulate-t-end-beyond-the-step-budget", ("simulate", "--t-end", "1e9"), 2,
      "more than the step budget"),
    C("simulate-kick-after-the-end", (*SIM, "--kick", "1:pi/2"), 2,
      "--kick 1:pi/2: time 1 s is outside the run (0, --t-end = 0.5 s)"),
    C("simulate-kick-at-the-end", (*SIM, "--kick", "0.5:pi/2"), 2, "time 0.5 s is outside the run"),
    C("simulate-kick-at-zero", (*SIM, "--kick", "0:1"), 2, "time 0 s is outside the run"),
    C("simulate-kick-without-angle", (*SIM, "--kick", "0.2"), 2, "--kick expects TIME:DPHI"),
    C("simulate-kick-bad-angle", (*SIM, "--kick", "0.2:abc"), 2, "cannot read 'abc'"),
    C("simulate-tolerances-of-one", (*SIM, "--rtol", "1", "--atol", "1"), 2,
      "--rtol = 1.0: must be in [1e-14, 0.01]"),
    C("simulate-rtol-zero", (*SIM, "--rtol", "0"), 2, "--rtol = 0.0: must be in"),
    C("simulate-atol-negative", (*SIM, "--atol", "-1e-9"), 2, "--atol = -1e-09: must be in"),
    C("simulate-body-of-a-nanogram", ("simulate", "--set", "M1=1e-9"), 2,
      "M1 = 1e-09, kx1 = 1.235e+06, fx1 = 20) needs at least"),
    C("simulate-unknown-backend", (*SIM, "--backend", "euler"), 2,
      "Invalid value for '--backend'"),
    C("simulate-unknown-motor", (*SIM, "--motor", "magic"), 2, "Invalid value for '--motor'"),
    C("simulate-out-in-a-missing-folder", (*SIM, "--out", "{tmp}/no/dir/x.nc"), 1,
      "'{tmp}/no/dir/x.nc': No such folder", absent=("no",)),
    C("simulate-out-is-a-folder", (*SIM, "--out", "{tmp}"), 1, "Is a directory"),
    C("simulate-out-on-a-read-only-mount", (*SIM, "--out", "{mnt}/x.nc"), 1,
      "Read-only file system", mount="ro"),
    C("simulate-out-on-a-full-disk", ("simulate", "--t-end", "40", "--out", "{mnt}/x.nc"), 1,
      "cannot write NetCDF file '{mnt}/x.nc': No space left on device", mount="full:2m",
      absent=("mnt/x.nc",)),
    C("simulate-out-on-a-full-disk-keeps-the-old-file",
      ("simulate", "--t-end", "40", "--out", "{mnt}/x.nc"), 1, "No space left on device",
      mount="full:2m", setup=_write("mnt/x.nc", "the previous run\n"), unchanged=("mnt/x.nc",)),
    # -- motor data (--set motorN.FIELD, [motorN] tables) --------------------------------
    C("motor-unknown-field", (*SIM, "--set", "motor2.nope=1"), 2,
      "motor2.nope: not a field of KlossMotor"),
    C("motor-value-nan", (*SIM, "--set", "motor2.f_supply=nan"), 2,
      "motor2.f_supply = 'nan': cannot read 'nan'"),
    C("motor-negative-supply-frequency", (*SIM, "--set", "motor2.f_supply=-5"), 2,
      "f_supply = -5.0: must be finite and > 0 (unit: Hz)"),
    C("motor-data-in-a-command-without-motors", ("params", "--set", "motor1.f_supply=50"), 2,
      "motor data apply to simulate, lock-range and sweep --simulate"),
    C("motor-table-string-value", (*SIM, "--config", F), 2,
      "motor1.f_supply = 'fast': expected a number",
      setup=_write("p.toml", '[motor1]\nf_supply = "fast"\n')),
    C("motor-data-for-an-ideal-drive", (*SIM, "--motor", "ideal", "--set", "motor1.f_supply=50"),
      2, "ideal drives take no motor data"),
    # -- sweep -------------------------------------------------------------------------
    C("sweep-axis-given-twice",
      (*SWEEP_Q, "--axis", "kpsi1=2e4:8e4:3", "--axis", "kpsi1=1e4,2e4"), 2,
      "--axis kpsi1 is given twice", absent=("s.zarr",)),
    C("sweep-axis-without-equals", (*SWEEP_Q, "--axis", "kpsi1"), 2,
      "--axis expects NAME=START:STOP:NUM"),
    C("sweep-axis-zero-points", (*SWEEP_Q, "--axis", "kpsi1=1:2:0"), 2,
      "NUM = '0' must be a positive integer"),
    C("sweep-axis-start-stop-only", (*SWEEP_Q, "--axis", "kpsi1=1:2"), 2,
      "expected START:STOP:NUM"),
    C("sweep-axis-of-a-trillion-points", (*SWEEP_Q, "--axis", "kpsi1=1:2:1e12"), 2,
      "NUM = '1e12': at most 10000000 points per axis"),
    C("sweep-grid-beyond-memory",
      (*SWEEP_Q, "--axis", "kpsi1=1e4:8e4:1e6", "--axis", "rl=0:6:1e6"), 2,
      "a grid of 1e+12 points", absent=("s.zarr",)),
    C("sweep-axis-unknown-name", (*SWEEP_Q, "--axis", "kpsi9=1,2"), 2,
      "sweep axis 'kpsi9' is not a Params field", absent=("s.zarr",)),
    C("sweep-axis-nan", (*SWEEP_Q, "--axis", "kpsi1=1,nan"), 2, "cannot read 'nan'"),
    C("sweep-unknown-quantity",
      ("sweep", "--axis", "kpsi1=1,2", "--quantity", "H9", "--store", "{tmp}/s.zarr"), 2,
      "unknown quantity 'H9'", absent=("s.zarr",)),
    C("sweep-quantity-and-simulate", (*SWEEP_S, "--quantity", "H1"), 2,
      "give exactly one of --quantity NAMES or --simulate"),
    C("sweep-scheduler-and-workers",
      (*SWEEP_S, "--scheduler", "tcp://127.0.0.1:9", "--workers", "2"), 2,
      "--scheduler and --workers exclude each other"),
    C("sweep-zero-workers", (*SWEEP_S, "--workers", "0"), 2, "--workers = 0: must be >= 1"),
    C("sweep-zero-chunk-size", (*SWEEP_Q, "--axis", "kpsi1=1,2", "--chunk-size", "0"), 2,
      "--chunk-size = 0: must be >= 1"),
    C("sweep-zero-t-end", (*SWEEP_S, "--t-end", "0"), 2, "--t-end = 0.0: must be finite and > 0"),
    C("sweep-store-is-a-file", (*SWEEP_Q, "--axis", "kpsi1=2e4,3e4"), 2,
      "is a file, not a Zarr store folder", setup=_write("s.zarr", "my notes\n"),
      unchanged=("s.zarr",)),
    C("sweep-store-holds-another-grid", (*SWEEP_Q, "--axis", "kpsi1=2e4:8e4:4"), 2,
      "holds a grid over ['kpsi1'] shape [3]; requested grid over ['kpsi1'] shape [4]",
      setup=_store),
    C("sweep-store-is-another-folder", (*SWEEP_Q, "--axis", "kpsi1=2e4,3e4"), 2,
      "exists and is not a vibrosync sweep store", setup=_not_a_store,
      unchanged=("s.zarr/notes.txt",)),
    C("sweep-store-on-a-read-only-mount",
      ("sweep", "--axis", "kpsi1=2e4,3e4", "--quantity", "H1", "--store", "{mnt}/s.zarr"), 1,
      "Read-only file system", mount="ro"),
    C("sweep-store-on-a-full-disk",
      ("sweep", "--axis", "kpsi1=2e4:8e4:300", "--axis", "rl=0.5:6:300", "--quantity",
       "H1,zeta,theta_stable", "--chunk-size", "100", "--store", "{mnt}/s.zarr"), 1,
      "cannot write sweep store '{mnt}/s.zarr': No space left on device", mount="full:64k"),
    C("sweep-resume-on-a-read-only-mount",
      ("sweep", "--axis", "kpsi1=2e4,5e4,8e4", "--quantity", "H1", "--store", "{mnt}/s.zarr"),
      1, "cannot write sweep store '{mnt}/s.zarr': Read-only file system", mount="full:1m",
      setup=_store_in_mount, remount_ro=True),
    C("sweep-unreachable-scheduler", (*SWEEP_S, "--scheduler", "tcp://127.0.0.1:9"), 1,
      "cannot reach the Dask scheduler at 'tcp://127.0.0.1:9'", timeout=60.0),
    # -- sweep-plot --------------------------------------------------------------------
    C("sweep-plot-missing-store", ("sweep-plot", "{tmp}/none.zarr", "H1"), 2, "no sweep store"),
    C("sweep-plot-store-is-a-file", ("sweep-plot", "{tmp}/s.zarr", "H1", "--out", "{tmp}/a.png"),
      2, "is not a complete vibrosync sweep store", setup=_write("s.zarr", "x\n"),
      absent=("a.png",)),
    C("sweep-plot-unknown-variable",
      ("sweep-plot", "{tmp}/s.zarr", "H9", "--out", "{tmp}/a.png"), 2,
      "'H9' is not in the store (variables: H1", setup=_store, absent=("a.png",)),
    C("sweep-plot-text-variable",
      ("sweep-plot", "{tmp}/s.zarr", "status", "--out", "{tmp}/a.png"), 2,
      "'status' is not numeric", setup=_store, absent=("a.png",)),
    C("sweep-plot-unknown-format",
      ("sweep-plot", "{tmp}/s.zarr", "H1", "--out", "{tmp}/a.xyz"), 2,
      "unknown image format 'xyz'", setup=_store, absent=("a.xyz",)),
    C("sweep-plot-out-in-a-missing-folder",
      ("sweep-plot", "{tmp}/s.zarr", "H1", "--out", "{tmp}/no/a.png"), 1,
      "cannot write image '{tmp}/no/a.png': No such folder", setup=_store),
    C("sweep-plot-out-on-a-full-disk",
      ("sweep-plot", "{tmp}/s.zarr", "H1", "--out", "{mnt}/a.png"), 1,
      "cannot write image '{mnt}/a.png': No space left on device", setup=_store,
      mount="full:16k", absent=("mnt/a.png",)),
    C("sweep-plot-out-on-a-read-only-mount",
      ("sweep-plot", "{tmp}/s.zarr", "H1", "--out", "{mnt}/a.png"), 1,
      "cannot write image '{mnt}/a.png': Read-only file system", setup=_store, mount="ro"),
    # -- lock-range --------------------------------------------------------------------
    C("lock-range-zero-step", ("lock-range", "--step", "0"), 2,
      "--step = 0.0: must be finite and > 0 (unit of --param f2)"),
    C("lock-range-negative-step", ("lock-range", "--step", "-0.1"), 2,
      "--step = -0.1: must be finite and > 0"),
    C("lock-range-negative-tolerance", ("lock-range", "--tolerance", "-1"), 2,
      "--tolerance = -1.0: must be finite and > 0"),
    C("lock-range-tolerance-above-step",
      ("lock-range", "--step", "0.01", "--tolerance", "0.1"), 2,
      "--tolerance = 0.1: must not exceed --step = 0.01"),
    C("lock-range-window-longer-than-run", ("lock-range", "--t-end", "5", "--window", "8"), 2,
      "--window = 8.0: must be in (0, --t-end = 5.0)"),
    C("lock-range-ideal-motor", ("lock-range", "--motor", "ideal"), 2,
      "ideal drives cannot be detuned"),
    C("lock-range-unknown-parameter", ("lock-range", "--param", "f3"), 2,
      "parameter = 'f3': expected f1, f2 or motor1.FIELD"),
    C("lock-range-unknown-motor-field", ("lock-range", "--param", "motor2.nope"), 2,
      "has no 'nope'"),
    # -- reproduce (checked before the first stage, except the full disk) --------------
    C("reproduce-out-is-a-file", ("reproduce", "--quick", "--out", "{tmp}/out"), 1,
      "cannot write --out folder '{tmp}/out': Exists and is not a folder",
      setup=_write("out", "keep me\n"), unchanged=("out",)),
    C("reproduce-out-below-a-file", ("reproduce", "--quick", "--out", "{tmp}/out/rep"), 1,
      "cannot write --out folder '{tmp}/out/rep': Not a directory",
      setup=_write("out", "keep me\n"), unchanged=("out",)),
    C("reproduce-out-on-a-read-only-mount", ("reproduce", "--quick", "--out", "{mnt}/rep"), 1,
      "cannot write --out folder '{mnt}/rep': Read-only file system", mount="ro"),
    C("reproduce-on-a-full-disk", ("reproduce", "--quick", "--out", "{mnt}/rep"), 1,
      "No space left on device", mount="full:300k"),
    # -- Ctrl-C ------------------------------------------------------------------------
    C("simulate-ctrl-c", ("simulate", "--t-end", "3000", "--out", "{tmp}/x.nc"), 130,
      # 3000 s take several seconds of integration even with the fast method, so the
      # signal comes during the run (under load it may come before the run starts: either
      # way nothing is written)
      "nothing was written", interrupt_after=2.0,
      absent=("x.nc",)),
    C("sweep-ctrl-c",
      ("sweep", "--axis", "kpsi1=3e4:8e4:400", "--simulate", "--t-end", "20", "--workers", "1",
       "--chunk-size", "1", "--store", "{tmp}/s.zarr"), 130,
      "interrupted: sweep stopped; completed chunks are kept in '{tmp}/s.zarr'",
      interrupt_when="s.zarr/zarr.json", interrupt_after=2.0),
    C("reproduce-ctrl-c", ("reproduce", "--quick", "--out", "{tmp}/rep"), 130,
      "interrupted: reproduction stopped; the files written so far are in '{tmp}/rep'",
      interrupt_when="rep/runs", interrupt_after=2.0),
)


# ====================================================================== running


def _env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items()
           if k not in ("VIBROSYNC_DEBUG", "VIBROSYNC_PROGRESS")}
    env["PYTHONPATH"] = os.pathsep.join([str(SRC), *filter(None, [env.get("PYTHONPATH")])])
    return env


def _mount_allowed() -> str | None:
    """None if tmpfs mounts work here, else why not."""
    if not hasattr(os, "geteuid") or os.geteuid() != 0:
        return "file faults need root to mount tmpfs file systems"
    probe = Path(f"/tmp/vibrosync-mount-probe-{os.getpid()}")
    probe.mkdir(exist_ok=True)
    try:
        ok = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(probe)],
                            capture_output=True, text=True)
        if ok.returncode != 0:
            return f"mount refused: {ok.stderr.strip() or ok.returncode}"
        subprocess.run(["umount", str(probe)], capture_output=True)
        return None
    except OSError as exc:
        return f"cannot run mount: {exc}"
    finally:
        probe.rmdir()


@dataclass
class Outcome:
    code: int | None
    stdout: str
    stderr: str
    files: list[str] = field(default_factory=list)  # every path under the case folder
    contents: dict[str, bytes] = field(default_factory=dict)  # of the ``unchanged`` paths
    before: dict[str, bytes] = field(default_factory=dict)
    skipped: str | None = None
    folder: Path | None = None


def _mount(target: Path, spec: str) -> None:
    target.mkdir(parents=True, exist_ok=True)
    opts = "ro,size=1m" if spec == "ro" else f"size={spec.split(':', 1)[1]}"
    subprocess.run(["mount", "-t", "tmpfs", "-o", opts, "tmpfs", str(target)],
                   check=True, capture_output=True)


def _umount(target: Path) -> None:
    if subprocess.run(["umount", str(target)], capture_output=True).returncode != 0:
        subprocess.run(["umount", "-l", str(target)], capture_output=True)


def _default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _interrupt(proc: subprocess.Popen[str], case: Case, tmp: Path) -> None:
    armed = time.monotonic()
    if case.interrupt_when is not None:
        marker = tmp / case.interrupt_when
        while not marker.exists() and proc.poll() is None:
            if time.monotonic() - armed > case.timeout:
                return
            time.sleep(0.05)
        armed = time.monotonic()
    while time.monotonic() - armed < (case.interrupt_after or 0.0):
        if proc.poll() is not None:
            return
        time.sleep(0.05)
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)


def run_case(case: Case, tmp: Path, mount_refused: str | None) -> Outcome:
    tmp.mkdir(parents=True, exist_ok=True)
    mnt = tmp / "mnt"
    if case.mount is not None:
        if mount_refused is not None:
            return Outcome(None, "", "", skipped=mount_refused, folder=tmp)
        _mount(mnt, case.mount)
    try:
        if case.setup is not None:
            case.setup(tmp)
        if case.remount_ro:
            subprocess.run(["mount", "-o", "remount,ro", str(mnt)], check=True,
                           capture_output=True)
        before = {p: (tmp / p).read_bytes() for p in case.unchanged}
        argv = [a.replace("{tmp}", str(tmp)).replace("{mnt}", str(mnt)) for a in case.argv]
        # the child gets the default SIGINT disposition of a terminal's foreground job: a
        # test run started in the background of a non-interactive shell inherits SIGINT
        # ignored, and a Ctrl-C case would then see the command finish (exit 0)
        proc = subprocess.Popen([sys.executable, "-m", "vibrosync.cli", *argv], env=_env(),
                                cwd=tmp, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                text=True, preexec_fn=_default_sigint)
        if case.interrupt_after is not None:
            _interrupt(proc, case, tmp)
        try:
            out, err = proc.communicate(timeout=case.timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            out, err = proc.communicate()
        files = sorted(str(p.relative_to(tmp)) for p in tmp.rglob("*"))
        contents = {p: (tmp / p).read_bytes() for p in case.unchanged if (tmp / p).is_file()}
        return Outcome(proc.returncode, out, err, files, contents, before, folder=tmp)
    finally:
        if case.mount is not None:
            _umount(mnt)


@pytest.fixture(scope="module")
def outcomes(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory
             ) -> dict[str, Outcome]:
    """Run the selected cases concurrently, once per module."""
    prefix = f"{request.node.nodeid}::test_catalogue["
    selected = {item.nodeid[len(prefix):-1] for item in request.session.items
                if item.nodeid.startswith(prefix)}
    cases = [c for c in CASES if c.id in selected]
    refused = _mount_allowed() if any(c.mount for c in cases) else None
    root = tmp_path_factory.mktemp("faults")
    # the cases that mostly wait (Ctrl-C timers, the scheduler timeout, full disks) first,
    # so that the quick ones fill the gaps
    slow = sorted(cases, key=lambda c: (c.interrupt_after is None, c.timeout > 60,
                                        not (c.mount or "").startswith("full")))
    with cf.ThreadPoolExecutor(max_workers=4) as pool:
        futures = {c.id: pool.submit(run_case, c, root / c.id, refused) for c in slow}
        return {k: f.result() for k, f in futures.items()}


def test_catalogue_size() -> None:
    assert len(CASES) >= 60
    assert len({c.id for c in CASES}) == len(CASES)
    codes = {c.code for c in CASES}
    assert codes == {1, 2, 130}


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_catalogue(case: Case, outcomes: dict[str, Outcome]) -> None:
    got = outcomes[case.id]
    if got.skipped is not None:
        pytest.skip(got.skipped)
    assert got.folder is not None
    where = f"exit {got.code}; stderr: {got.stderr!r}"
    assert "Traceback" not in got.stderr + got.stdout, where
    assert got.code == case.code, where
    lines = got.stderr.strip().splitlines()
    assert len(lines) == 1, where
    prefix = "interrupted: " if case.code == 130 else "error: "
    assert lines[0].startswith(prefix), where
    expected = case.fragment.replace("{tmp}", str(got.folder))
    expected = expected.replace("{mnt}", str(got.folder / "mnt"))
    assert expected in lines[0], where
    # nothing half-written: no temporary file, no output the case must not leave
    leftovers = [f for f in got.files if f.endswith(".tmp") or ".vibrosync-probe." in f
                 or f.endswith(".partial")]
    assert leftovers == [], leftovers
    for path in case.absent:
        assert path not in got.files, f"{path} left behind: {got.files}"
    for path in case.unchanged:
        assert got.contents.get(path) == got.before[path], f"{path} changed"
