"""The text syntax of every command-line value and parameter-file entry, in one place
(layer 0: imports nothing from the package but its exceptions).

- a number: :func:`parse_value` (``5e4``, ``pi/3``, ``2*pi``; evaluated by walking the
  expression tree, never ``eval``);
- ``--set motorN.FIELD=VALUE``: :func:`parse_motor_assignment` (``--set NAME=VALUE`` of a
  :class:`~vibrosync.Params` field is :func:`vibrosync.theory.params.parse_assignment`,
  which checks the name against the fields with this module's :func:`parse_value`);
- ``--axis NAME=START:STOP:NUM`` / ``NAME=V1,V2,...``: :func:`parse_axis`;
- ``--sample NAME=KIND:A:B``: :func:`parse_distribution`;
- ``--kick TIME:DPHI``: :func:`parse_kick`;
- ``--point LABEL=BODY:X,Y`` (a named point of a described machine): :func:`parse_point`.

Every error is a :class:`~vibrosync.errors.ParameterError` (a ``ValueError``) of one line
that quotes the text it could not read.
"""

from __future__ import annotations

import ast
import math
import operator
import re

import numpy as np

from vibrosync.errors import CliError, ParameterError

__all__ = [
    "DISTRIBUTIONS",
    "MAX_AXIS_POINTS",
    "MAX_EXPRESSION",
    "MOTOR_TABLES",
    "parse_axis",
    "parse_distribution",
    "parse_kick",
    "parse_motor_assignment",
    "parse_point",
    "parse_value",
]

#: Most points one axis of a grid may have (a typing slip such as ``1:2:1e9`` is refused
#: before anything is allocated).
MAX_AXIS_POINTS = 10_000_000

#: Monte-Carlo distributions: ``uniform`` and ``loguniform`` on [A, B], ``normal`` (mean A,
#: standard deviation B).
DISTRIBUTIONS = ("uniform", "loguniform", "normal")

#: The motor tables of a parameter file and the heads of ``--set motorN.FIELD=VALUE``.
MOTOR_TABLES = ("motor1", "motor2")



_BINOPS = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.Pow: operator.pow,
}
_UNARY = {ast.UAdd: operator.pos, ast.USub: operator.neg}
_NAMES = {"pi": math.pi, "e": math.e, "tau": math.tau}


def _eval(node: ast.AST) -> float:
    if isinstance(node, ast.Expression):
        return _eval(node.body)
    if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(
        node.value, bool
    ):
        return float(node.value)
    if isinstance(node, ast.Name) and node.id in _NAMES:
        return _NAMES[node.id]
    if isinstance(node, ast.BinOp) and type(node.op) in _BINOPS:
        return _BINOPS[type(node.op)](_eval(node.left), _eval(node.right))
    if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
        return _UNARY[type(node.op)](_eval(node.operand))
    raise ValueError("unsupported expression")


#: Longest expression accepted as a value (characters): enough for any number or formula
#: like ``2*pi/3 + 1e-3``, short enough that parsing cannot exhaust time, stack or memory.
MAX_EXPRESSION = 100


def parse_value(text: str) -> float:
    """Parse a number written as ``5e4``, ``pi/3``, ``2*pi``, ``-1.5`` (no other names).

    At most :data:`MAX_EXPRESSION` characters; the result must be finite.  Raises
    :class:`ParameterError` (a ``ValueError``) for anything else.
    """
    if not isinstance(text, str):
        raise ParameterError(f"cannot read {text!r} as a number: expected text")
    if len(text) > MAX_EXPRESSION:
        raise ParameterError(
            f"cannot read {text[:20]!r}... as a number: {len(text)} characters, at most "
            f"{MAX_EXPRESSION} allowed"
        )
    try:
        value = float(_eval(ast.parse(text.strip(), mode="eval")))
    except (SyntaxError, ValueError, ZeroDivisionError, OverflowError, TypeError,
            RecursionError, MemoryError):
        raise ParameterError(
            f"cannot read {text!r} as a number (use e.g. 5e4, pi/3, 2*pi)"
        ) from None
    if not math.isfinite(value):
        raise ParameterError(f"cannot read {text!r} as a number: the result {value} is not finite")
    return value


def parse_motor_assignment(text: str) -> tuple[str, float] | None:
    """``motor1.FIELD=VALUE`` / ``motor2.FIELD=VALUE`` as given to ``--set``: (key, value),
    or None when ``text`` does not name a motor (the field itself is checked against the
    motor model by :func:`vibrosync.machine.motors.apply_motor_overrides`)."""
    name, eq, raw = text.partition("=")
    head, dot, attr = name.strip().partition(".")
    if not (eq and dot and head in MOTOR_TABLES):
        return None
    if not attr:
        raise ParameterError(f"--set {text!r}: expected {head}.FIELD=VALUE", field_name=name)
    try:
        value = parse_value(raw)
    except ValueError as exc:
        raise ParameterError(f"{name.strip()} = {raw.strip()!r}: {exc}", field_name=name) from None
    return name.strip(), value


_AXIS_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)?$")
#: A field path of a described machine (``exciter.motor-2.motor.f_supply``): dotted parts
#: of letters, digits, '_' and '-' (the names of machine entries).
_PATH_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_-]*(\.[A-Za-z_][A-Za-z0-9_-]*)*$")


def parse_axis(text: str, *, path: bool = False) -> tuple[str, np.ndarray]:
    """Parse a sweep axis as given on the command line.

    ``"kpsi1=2e4:8e4:61"`` -> ``("kpsi1", np.linspace(2e4, 8e4, 61))`` (start:stop:num,
    both ends included); ``"rl=0.5,1,2"`` -> a list; ``"beta1=pi/6"`` -> one value.
    Numbers may be expressions such as ``pi/3`` (see :func:`parse_value`).  ``path=True``:
    NAME is a machine's field path (``body.screen.mass``, checked against the machine by
    :func:`vibrosync.machines.paths.check_paths`).
    """
    if "=" not in text:
        raise ParameterError(f"--axis expects NAME=START:STOP:NUM or NAME=V1,V2,..., got {text!r}")
    name, _, spec = text.partition("=")
    name, spec = name.strip(), spec.strip()
    if not (_PATH_NAME if path else _AXIS_NAME).match(name):
        what = "field path" if path else "parameter name"
        raise ParameterError(f"--axis {text!r}: {name!r} is not a {what}", field_name=name)
    if not spec:
        raise ParameterError(f"--axis {text!r}: no values after '='", field_name=name)
    try:
        if ":" in spec:
            parts = spec.split(":")
            if len(parts) != 3:
                raise ValueError("expected START:STOP:NUM")
            start, stop = parse_value(parts[0]), parse_value(parts[1])
            num_f = parse_value(parts[2])
            if num_f != int(num_f) or num_f < 1:
                raise ValueError(f"NUM = {parts[2]!r} must be a positive integer")
            if num_f > MAX_AXIS_POINTS:
                raise ValueError(f"NUM = {parts[2]!r}: at most {MAX_AXIS_POINTS} points per axis")
            values = np.linspace(start, stop, int(num_f))
        else:
            values = np.array([parse_value(v) for v in spec.split(",") if v.strip()])
            if values.size == 0:
                raise ValueError("no values")
    except ValueError as exc:
        raise ParameterError(f"--axis {text!r}: {exc}", field_name=name) from None
    return name, values


def parse_distribution(text: str) -> tuple[str, tuple[str, float, float]]:
    """Parse a Monte-Carlo variable as given on a command line.

    ``"kpsi1=uniform:2e4:8e4"`` -> ``("kpsi1", ("uniform", 2e4, 8e4))``; kinds as in
    :class:`MonteCarlo` (``uniform``, ``loguniform``, ``normal``).
    """
    if "=" not in text:
        raise ParameterError(f"expected NAME=KIND:A:B, got {text!r}")
    name, _, spec = text.partition("=")
    name = name.strip()
    if not _AXIS_NAME.match(name):
        raise ParameterError(f"{text!r}: {name!r} is not a parameter name", field_name=name)
    parts = spec.strip().split(":")
    if len(parts) != 3 or parts[0] not in DISTRIBUTIONS:
        raise ParameterError(
            f"{text!r}: expected NAME=KIND:A:B with KIND one of {', '.join(DISTRIBUTIONS)}",
            field_name=name,
        )
    try:
        a, b = parse_value(parts[1]), parse_value(parts[2])
    except ValueError as exc:
        raise ParameterError(f"{text!r}: {exc}", field_name=name) from None
    return name, (parts[0], a, b)


def parse_kick(text: str) -> tuple[float, float]:
    """``--kick T:DPHI`` (e.g. ``20:pi/2``): add DPHI rad to EB2's phase at T s."""
    if ":" not in text:
        raise CliError(f"--kick expects TIME:DPHI (e.g. 20:pi/2), got {text!r}")
    t_text, _, d_text = text.partition(":")
    try:
        return parse_value(t_text), parse_value(d_text)
    except ValueError as exc:
        raise CliError(f"--kick {text!r}: {exc}") from None


def parse_point(text: str) -> tuple[str, tuple[str, tuple[float, float]]]:
    """``--point LABEL=BODY:X,Y`` (e.g. ``feed=screen:1.2,0``): a named point of a body
    (body frame, m) -> ``(label, (body, (x, y)))``; the body is checked by the machine."""
    label, eq, spec = text.partition("=")
    body, colon, xy = spec.partition(":")
    label, body = label.strip(), body.strip()
    parts = xy.split(",")
    if not (eq and colon and label and body and len(parts) == 2):
        raise CliError(f"--point expects LABEL=BODY:X,Y (e.g. feed=screen:1.2,0), got {text!r}")
    if not _PATH_NAME.match(label) or "." in label:
        raise CliError(f"--point {text!r}: {label!r} is not a name (letters, digits, _ -)")
    try:
        return label, (body, (parse_value(parts[0]), parse_value(parts[1])))
    except ValueError as exc:
        raise CliError(f"--point {text!r}: {exc}") from None
