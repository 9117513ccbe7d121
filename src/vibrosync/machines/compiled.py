"""Compiled right-hand side and stepper of any machine structure, generated and cached.

:func:`load` returns a module holding, for one :class:`~vibrosync.machines.equations.
Structure`:

* ``rhs(t, y, P, kinds, MP, dy, te)``: d(state)/dt, the equations of
  :mod:`vibrosync.machines.equations` (SymPy, common subexpressions eliminated) printed as
  straight-line Numba code, with the small mass matrix solved by an LDL^T factorization
  written out for its sparsity pattern (rotor rows first: their Schur complement onto the
  host's block, the same elimination the paper machine's hand-written right-hand side
  does); motors through :mod:`vibrosync.machine.motor_kernels`; an ideal drive's row
  and column are removed (phi'' = 0) and its torque is b . z'' - F_phi;
* ``torques`` and ``rhs_loop``, and ``integrate(y, t0, t1, t_pause, P, kinds, MP, rtol,
  atol, ctrl, max_step, fixed_step, t_out, out, k_out, limits, stall_window, max_steps,
  stats)``: the package's one stepper loop (:mod:`vibrosync.integrate.stepper`, the
  contract of :func:`vibrosync.integrate.dop853.integrate`) compiled with that
  right-hand side, through the system block of :mod:`vibrosync.machines.stepper`, its
  scratch allocated once per call.

The module text (:func:`source`) is the stepper's text with its system block replaced
by the hooks of :mod:`vibrosync.machines.stepper`, whose machine block is replaced by the
generated code.  It is written once per structure (and per version of the generator, the
stepper and the compiled files they inline) to ``$VIBROSYNC_CACHE_DIR`` (default
``~/.cache/vibrosync/machines``) and Numba caches its machine code beside it, so a second
process pays neither the SymPy derivation nor the compilation.  State layout: q (3 per
body, then the phases), q', then the motors' electrical states (``kinds`` holds their
counts and offsets).
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import sys
import tempfile
from pathlib import Path
from types import ModuleType
from typing import Any

from vibrosync.machines.equations import Structure, derive

__all__ = ["load", "load_template", "source", "instantiate", "cache_dir", "prune_cache",
           "cache_digest", "GENERATOR_VERSION"]

#: Bumped when the generated code changes shape (part of the cache key).
GENERATOR_VERSION = 2
_HOOKS_MARKS = ("# --- hooks: begin", "# --- hooks: end")
_MACHINE_MARKS = ("# --- machine: begin", "# --- machine: end")
#: The entry point with the machine's arguments, after the stepper's text (the stepper
#: loop is ``integrate`` until this rebinds the name).
_ENTRY = '''

_stepper = integrate


@numba.njit(cache=True, nogil=True)
def integrate(y, t0, t1, t_pause, P, kinds, MP, rtol, atol, ctrl, max_step, fixed_step,
              t_out, out, k_out, limits, stall_window, max_steps, stats):  # pragma: no cover
    """The stepper with this machine's arguments, its scratch allocated once per call."""
    work = np.empty((WORK_ROWS, y.shape[0]))
    return _stepper(0, y, t0, t1, t_pause, P, kinds, MP, MP, rtol, atol, ctrl, max_step,
                    fixed_step, t_out, out, k_out, limits, stall_window, max_steps, stats,
                    work)
'''
_loaded: dict[str, ModuleType] = {}


def cache_dir() -> Path:
    """Where generated modules live (``$VIBROSYNC_CACHE_DIR`` or ~/.cache/vibrosync)."""
    env = os.environ.get("VIBROSYNC_CACHE_DIR")
    if env:
        return Path(env) / "machines"
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "vibrosync" / "machines"


def _deps_digest() -> str:
    """The generator, the stepper template and every file their compiled code inlines."""
    pkg = Path(__file__).resolve().parent.parent
    h = hashlib.sha256(str(GENERATOR_VERSION).encode())
    for name in ("machines/compiled.py", "machines/equations.py", "machines/stepper.py",
                 "machine/motor_kernels.py", "integrate/stepper.py", "integrate/kernel.py",
                 "integrate/tableau.py", "integrate/health.py", "integrate/status.py"):
        h.update((pkg / name).read_bytes())
    from importlib.metadata import version

    h.update(f"{version('sympy')} {version('numba')} {sys.version}".encode())
    return h.hexdigest()[:12]


# ======================================================================================
# Code generation
# ======================================================================================
def _printer() -> Any:
    from sympy.printing.pycode import PythonCodePrinter

    class _P(PythonCodePrinter):
        def _print_Pow(self, expr: Any, rational: bool = False) -> str:
            b, e = expr.as_base_exp()
            if e.is_Integer and 2 <= int(e) <= 4:
                base = self.parenthesize(b, 100)
                return "*".join([base] * int(e))
            if e.is_Integer and int(e) == -1:
                return f"(1.0/{self.parenthesize(b, 100)})"
            return super()._print_Pow(expr, rational=rational)

    return _P({"fully_qualified_modules": True, "standard": "python3"})


def _system_block(st: Structure) -> str:
    import sympy as sp

    eq = derive(st)
    nb, ne = st.n_bodies, len(st.exciters)
    n = st.n_coordinates
    pr = _printer()
    zero_te = {s: 0 for s in eq.te}
    Mm = eq.mass_matrix
    F = eq.forcing.subs(zero_te)
    pattern = [(i, j) for i in range(n) for j in range(i + 1) if sp.expand(Mm[i, j]) != 0]
    exprs = [Mm[i, j] for i, j in pattern] + [F[i] for i in range(n)]
    repl, red = sp.cse(exprs, symbols=sp.numbered_symbols("c"), optimizations="basic")
    L: list[str] = []
    w = L.append
    w("from vibrosync.machine.motor_kernels import motor_derivs, motor_torque")
    w("")
    w(f"N_BODIES = {nb}")
    w(f"N_EXCITERS = {ne}")
    w(f"N_Q = {n}")
    w("")
    w("")
    w("@numba.njit(cache=True, nogil=True)")
    w("def rhs(t, y, P, kinds, MP, dy, te):  # pragma: no cover - compiled")
    w(f'    """Generated right-hand side of structure {st.key} (do not edit)."""')
    for k, s in enumerate(eq.q):
        w(f"    {s} = y[{k}]")
    for k, s in enumerate(eq.qd):
        w(f"    {s} = y[{n + k}]")
    for k, s in enumerate(eq.params):
        w(f"    {s} = P[{k}]")
    w(f"    for k in range({n}):")
    w(f"        dy[k] = y[{n} + k]")
    for sym, ex in repl:
        w(f"    {sym} = {pr.doprint(ex)}")
    for (i, j), ex in zip(pattern, red[:len(pattern)], strict=True):
        w(f"    A_{i}_{j} = {pr.doprint(ex)}")
    for i in range(n):
        w(f"    F_{i} = {pr.doprint(red[len(pattern) + i])}")
    entries = {(i, j): f"A_{i}_{j}" for i, j in pattern}
    # motors, and ideal drives (phi'' = 0: their row and column leave the solve)
    for i in range(ne):
        row = 3 * nb + i
        dphi = eq.qd[row]
        w(f"    te[{i}] = 0.0")
        w(f"    K_{i} = kinds[{i}]")
        w(f"    if K_{i} > 0:")
        w(f"        ns = kinds[{ne + i}]")
        w(f"        off = kinds[{2 * ne + i}]")
        w("        if ns > 0:")
        w("            xs = y[off:off + ns]")
        w(f"            te[{i}] = motor_torque(K_{i}, MP[{i}], {dphi}, xs)")
        w(f"            motor_derivs(K_{i}, MP[{i}], {dphi}, xs, dy[off:off + ns])")
        w("        else:")
        w(f"            te[{i}] = motor_torque(K_{i}, MP[{i}], {dphi}, y)")
        w(f"    Fo_{i} = F_{row}")
        w(f"    F_{row} = F_{row} + te[{i}]")
        cols = [c for c in range(n) if c != row and ((max(c, row), min(c, row)) in entries)]
        w(f"    if K_{i} == 0:")
        w(f"        F_{row} = 0.0")
        w(f"        W_{row}_{row} = 1.0")
        for c in cols:
            w(f"        W_{max(c, row)}_{min(c, row)} = 0.0")
        w("    else:")
        w(f"        W_{row}_{row} = A_{row}_{row}")
        for c in cols:
            key = (max(c, row), min(c, row))
            w(f"        W_{key[0]}_{key[1]} = A_{key[0]}_{key[1]}")
        entries[(row, row)] = f"W_{row}_{row}"
        for c in cols:
            key = (max(c, row), min(c, row))
            entries[key] = f"W_{key[0]}_{key[1]}"
    # LDL^T with the pattern: rotors first, then the bodies
    order = list(range(3 * nb, n)) + list(range(3 * nb))
    pos = {c: p for p, c in enumerate(order)}

    def ent(i: int, j: int) -> str | None:
        a, b = (i, j) if pos[i] >= pos[j] else (j, i)
        key = (max(a, b), min(a, b))
        return entries.get(key)

    def set_ent(i: int, j: int, name: str) -> None:
        entries[(max(i, j), min(i, j))] = name

    later: dict[int, list[int]] = {}
    for p, k in enumerate(order):
        w(f"    INV_{k} = 1.0 / {ent(k, k)}")
        lk = [i for i in order[p + 1:] if ent(i, k) is not None]
        later[k] = lk
        for i in lk:
            w(f"    L_{i}_{k} = {ent(i, k)} * INV_{k}")
        for a_, i in enumerate(lk):
            for j in lk[:a_ + 1]:
                old = ent(i, j)
                name = f"U_{max(i, j)}_{min(i, j)}_{k}"
                upd = f"L_{i}_{k} * {ent(j, k)}"
                w(f"    {name} = {old} - {upd}" if old else f"    {name} = -{upd}")
                set_ent(i, j, name)
    for k in order:
        w(f"    Z_{k} = F_{k}")
    for k in order:
        for i in later[k]:
            w(f"    Z_{i} = Z_{i} - L_{i}_{k} * Z_{k}")
    for k in order:
        w(f"    Z_{k} = Z_{k} * INV_{k}")
    for k in reversed(order):
        for i in later[k]:
            w(f"    Z_{k} = Z_{k} - L_{i}_{k} * Z_{i}")
    for k in range(n):
        w(f"    dy[{n + k}] = Z_{k}")
    for i in range(ne):
        row = 3 * nb + i
        cols = [c for c in range(n) if c != row and (max(c, row), min(c, row)) in
                {(a, b) for a, b in pattern}]
        terms = " + ".join(f"A_{max(c, row)}_{min(c, row)} * Z_{c}" for c in cols) or "0.0"
        w(f"    if K_{i} == 0:  # prescribed speed: the drive supplies b . z'' - F_phi")
        w(f"        te[{i}] = {terms} - Fo_{i}")
    w("")
    w("")
    w("@numba.njit(cache=True, nogil=True)")
    w("def torques(t, y, kinds, MP, te):  # pragma: no cover - compiled")
    w('    """The motors\' torques at a sample (False when one rotor is an ideal drive: its')
    w('    torque is a constraint force that needs the whole right-hand side)."""')
    w(f"    for i in range({ne}):")
    w("        if kinds[i] == 0:")
    w("            return False")
    w(f"    for i in range({ne}):")
    w("        te[i] = 0.0")
    w("        k = kinds[i]")
    w("        if k > 0:")
    w(f"            ns = kinds[{ne} + i]")
    w(f"            off = kinds[{2 * ne} + i]")
    w(f"            om = y[{n + 3 * nb} + i]")
    w("            if ns > 0:")
    w("                te[i] = motor_torque(k, MP[i], om, y[off:off + ns])")
    w("            else:")
    w("                te[i] = motor_torque(k, MP[i], om, y)")
    w("    return True")
    return "\n".join(L) + "\n"


def _split(text: str, marks: tuple[str, str]) -> tuple[str, str, str]:
    """(before, block, after): the lines before the one starting with marks[0], the lines
    from it through the one starting with marks[1], and the lines after."""
    lines = text.split("\n")
    i = next(k for k, line in enumerate(lines) if line.startswith(marks[0]))
    j = next(k for k, line in enumerate(lines) if line.startswith(marks[1]))
    return ("\n".join(lines[:i]) + "\n", "\n".join(lines[i:j + 1]) + "\n",
            "\n".join(lines[j + 1:]))


def instantiate(machine_block: str | None, title: str) -> str:
    """The text of a stepper module: :mod:`vibrosync.integrate.stepper` with its system
    block replaced by the hooks of :mod:`vibrosync.machines.stepper` (their machine block
    replaced by ``machine_block``; None: the hooks' own test problem), then the entry
    point with the machine's arguments.  ``title``: the first line of its docstring."""
    from vibrosync.integrate.stepper import SYSTEM_MARKS

    here = Path(__file__).resolve().parent
    template = (here.parent / "integrate" / "stepper.py").read_text(encoding="utf-8")
    hooks = (here / "stepper.py").read_text(encoding="utf-8")
    _, block, _ = _split(hooks, _HOOKS_MARKS)
    if machine_block is not None:
        before, _, after = _split(block, _MACHINE_MARKS)
        block = before + machine_block + after
    head, _, tail = _split(template, SYSTEM_MARKS)
    doc_end = head.index('"""', 3) + 3
    head = (f'"""{title}: do not edit.\n\nThe stepper loop of vibrosync.integrate.stepper '
            'with the system block of\nvibrosync.machines.stepper (vibrosync.machines.'
            'compiled).\n"""' + head[doc_end:])
    return head + block + tail + _ENTRY


def source(st: Structure) -> str:
    """The text of the generated module of ``st`` (module docstring)."""
    return instantiate(_system_block(st), f"Generated for machine structure {st.key}")


def load_template() -> ModuleType:
    """The stepper module of the hooks' own test problem (:mod:`vibrosync.machines.
    stepper`: y'' = -P[0]^2 y, te[0] = P[0] t), compiled and cached like a machine's."""
    key = f"template_{_deps_digest()}"
    return _load_text(key, lambda: instantiate(None, "The stepper of the hooks' test problem"))


def load(st: Structure) -> ModuleType:
    """The compiled module of structure ``st`` (generated on first use, then cached)."""
    return _load_text(f"{st.key}_{_deps_digest()}", lambda: source(st))


def _load_text(key: str, text_of: Any) -> ModuleType:
    """The module ``machine_{key}`` of the cache folder (written from ``text_of()`` if it
    is not there yet), imported once per process."""
    if key in _loaded:
        return _loaded[key]
    folder = cache_dir()
    path = folder / f"machine_{key}.py"
    if not path.exists():
        text = text_of()
        try:
            folder.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(dir=folder, suffix=".tmp")
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                f.write(text)
            os.replace(tmp, path)
        except OSError:  # read-only cache: a private folder of this process
            folder = Path(tempfile.mkdtemp(prefix="vibrosync-machines-"))
            path = folder / f"machine_{key}.py"
            path.write_text(text, encoding="utf-8")
    name = f"vibrosync_generated_machine_{key}"
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    _loaded[key] = mod
    return mod


def cache_digest() -> str:
    """The digest that ends the file names of this version's generated modules."""
    return _deps_digest()


def prune_cache(folder: Path | None = None) -> tuple[int, int]:
    """Remove the generated modules that this version of the package no longer loads.

    A module's file name ends with the digest of the generator, the stepper and the files
    its code inlines (:func:`_deps_digest`); every change to them (a new release) writes new
    modules beside the old ones.  This removes the modules (``machine_*.py``) whose digest
    is not the current one, with Numba's cache files of them (``__pycache__/machine_*``).
    Another installed version of the package sharing the folder regenerates its own on
    first use.  Returns (files removed, bytes freed).
    """
    folder = cache_dir() if folder is None else Path(folder)
    current = cache_digest()
    stale = [f for f in folder.glob("machine_*.py")
             if not f.stem.endswith("_" + current)]
    victims = list(stale)
    pycache = folder / "__pycache__"
    for f in stale:
        victims += pycache.glob(f.stem + ".*")
    n, freed = 0, 0
    for f in victims:
        try:
            size = f.stat().st_size
            f.unlink()
        except OSError:  # gone already (another process) or not ours to remove
            continue
        n, freed = n + 1, freed + size
    return n, freed
