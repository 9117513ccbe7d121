"""The cache of generated machine modules: prune_cache removes the modules (and Numba's
files of them) that this version no longer loads, and keeps this version's."""

from __future__ import annotations

from pathlib import Path

from vibrosync.machines import compiled


def _touch(path: Path, size: int) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(b"x" * size)
    return path


def test_prune_removes_other_versions_only(tmp_path: Path) -> None:
    digest = compiled.cache_digest()
    old = "0123456789ab" if digest != "0123456789ab" else "ba9876543210"
    keep = [_touch(tmp_path / f"machine_abcd_{digest}.py", 10),
            _touch(tmp_path / "__pycache__" / f"machine_abcd_{digest}.rhs-12.py311.nbi", 20),
            _touch(tmp_path / "notes.txt", 5)]
    gone = [_touch(tmp_path / f"machine_abcd_{old}.py", 100),
            _touch(tmp_path / f"machine_template_{old}.py", 200),
            _touch(tmp_path / "__pycache__" / f"machine_abcd_{old}.rhs-12.py311.nbi", 300),
            _touch(tmp_path / "__pycache__" / f"machine_abcd_{old}.rhs-12.py311.1.nbc", 400)]
    assert compiled.prune_cache(tmp_path) == (4, 1000)
    assert all(p.exists() for p in keep)
    assert not any(p.exists() for p in gone)
    assert compiled.prune_cache(tmp_path) == (0, 0)  # nothing left to remove


def test_prune_of_a_missing_folder_is_a_no_op(tmp_path: Path) -> None:
    assert compiled.prune_cache(tmp_path / "absent") == (0, 0)
