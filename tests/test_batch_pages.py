"""The samples of a long run live in base memory pages (no transparent huge pages): on
kernels that compact memory when a huge page is first touched, NumPy's huge pages made
the system time of writing the samples vary from 2 to 70 ms per 40 s run
(benchmarks/bench_batch.py).  Checked on the process's own memory map (Linux
/proc/self/smaps: ``nh`` in VmFlags is MADV_NOHUGEPAGE), never on times."""

from __future__ import annotations

import mmap
import sys

import pytest

from vibrosync import simulation as S
from vibrosync.theory.params import preset

pytestmark = pytest.mark.skipif(
    not sys.platform.startswith("linux") or not hasattr(mmap, "MADV_NOHUGEPAGE"),
    reason="Linux memory map and madvise",
)


def _vm_flags(address: int) -> set[str]:
    """The VmFlags of the mapping of this process that holds ``address``."""
    inside = False
    with open("/proc/self/smaps") as f:
        for line in f:
            head = line.split()[0]
            if "-" in head and not head.endswith(":"):
                lo, hi = (int(x, 16) for x in head.split("-"))
                inside = lo <= address < hi
            elif inside and head == "VmFlags:":
                return set(line.split()[1:])
    raise AssertionError(f"address {address:#x} is in no mapping")


def _address(result) -> int:
    return result.data["x1"].values.__array_interface__["data"][0]


def test_the_samples_of_a_run_are_in_base_pages():
    # 8 s at 1 ms: 8001 samples of 18 numbers, 1.2 MB; at 0.2 ms 5.8 MB (above NumPy's
    # 4 MB threshold for huge pages)
    r = S.simulate(preset("fig8"), t_end=8.0, sample_dt=2e-4)
    assert r.data.sizes["t"] == 40001
    assert "nh" in _vm_flags(_address(r))


def test_the_samples_of_a_batch_are_in_base_pages():
    # two runs of 16001 samples in one array of 4.6 MB
    runs = S.simulate_batch([preset("fig8"), preset("fig9")], t_end=8.0, sample_dt=5e-4)
    for r in runs:
        assert "nh" in _vm_flags(_address(r))
