"""Theory, simulation and the classical value for each example machine, as Markdown tables.

Run as ``python examples/machines/compare.py`` (about a minute once the generated
equations are cached; the first run derives and compiles each machine structure).  Each
example is simulated for 10 s from the linear steady state with the rotors at phase 0;
the values are those of the last 2 s.  Theory: Blekhman's first-order synchronization
(``vibrosync.machines.synchronization``) evaluated at the simulated mean speed with the
motors' simulated torque difference, and the linear response at that state.  Classical:
the vendors' amplitude rule 2 sum(m r)/M, the direction at right angles to the shafts'
line, the phase 0 / pi of the co-rotating pair on either side of l^2 = 2 J_O / M.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

import vibrosync as vs
from vibrosync._numeric import wrap_pi
from vibrosync.machines import load_machine, response, simulate_machine, synchronization
from vibrosync.simulation import paper_kick, simulate

HERE = Path(__file__).resolve().parent
WINDOW = (8.0, 10.0)


def _theory(m, run):
    w = run.mean_speeds(*WINDOW)
    groups = synchronization(m, speed=float(np.mean(w)))
    if not groups:
        return None, response(m, speed=float(np.mean(w)))
    (sa,) = groups
    if len(sa.exciters) == 2:
        net = [mt.torque(wi) - e.friction * wi for mt, e, wi in zip(run.motors, m.exciters, w,
                                                                    strict=True)]
        st = sa.states_at(net[1] - net[0])[0]
    else:
        sim = np.array([0.0] + [lk.mean for lk in run.phase_locks(*WINDOW)])
        st = min(sa.stable_states,
                 key=lambda s: float(np.max(np.abs(wrap_pi(sim - s.phases)))))
    return st, response(m, st.phases, speed=float(np.mean(w)))


def _row(label, theory, sim, classical, unit):
    def f(v):
        return "-" if v is None else f"{v:.4g}"
    return f"| {label} | {f(theory)} | {f(sim)} | {f(classical)} | {unit} |"


def report(name, m):
    run = simulate_machine(m, t_end=10.0)
    body = m.bodies[0].name
    st, resp = _theory(m, run)
    th = resp.point(body)
    sim = run.path_metrics(body, window=WINDOW)
    tot = m.totals()[0]
    rule = None
    if name in ("linear-screen", "circular-screen", "co-rotating-pair far"):
        rule = 2 * sum(e.static_moment for e in m.exciters) / tot.mass
    lines = [f"### {name}", "", "| quantity | theory | simulation | classical | unit |",
             "|---|---|---|---|---|"]
    lines.append(_row("stroke of the centre of mass", 1e3 * th.stroke, 1e3 * sim.stroke,
                      None if rule is None else 1e3 * rule, "mm"))
    lines.append(_row("axis ratio (minor/major)", th.axis_ratio, sim.axis_ratio,
                      0.0 if name.startswith("linear") else None, "1"))
    lines.append(_row("angle of the major axis", math.degrees(th.angle),
                      math.degrees(sim.angle), 45.0 if name == "linear-screen" else None, "deg"))
    lines.append(_row("peak acceleration", th.peak_acceleration_g, sim.peak_acceleration_g,
                      None, "g"))
    if st is not None:
        locks = run.phase_locks(*WINDOW)
        classical = {"co-rotating-pair": math.pi, "co-rotating-pair far": 0.0}
        for k, lk in enumerate(locks, start=1):
            lines.append(_row(f"phase {lk.exciter} - {lk.reference}", float(st.phases[k]),
                              lk.mean, classical.get(name), "rad"))
        lines.append(_row("capture torque", st.capture_torque, None, None, "N*m"))
    lines.append(_row("mean speed", float(np.mean(resp.speed)),
                      float(np.mean(run.mean_speeds(*WINDOW))), m.speed, "rad/s"))
    return "\n".join(lines) + "\n"


def ratio_report(name, m):
    """Exciters at two harmonics: the averaging (theory) against the simulation (the
    lock-range search of the generated equations, and a 30 s run at the range's centre)."""
    from vibrosync.analysis.averaging import detune
    from vibrosync.analysis.machine_locking import machine_lock_range
    from vibrosync.machines import machine_averaging
    from vibrosync.machines.motors import sized_motors

    avg = machine_averaging(m, thetas=np.linspace(0.0, 2 * math.pi, 24, endpoint=False))
    rng = machine_lock_range(m, "f2")
    slow, fast = sized_motors(m)
    run = simulate_machine(m, motors=(slow, detune(fast, avg.center)), t_end=30.0)
    (lock,) = run.phase_locks(25.0, 30.0)
    lines = [f"### {name} ({lock.definition})", "",
             "| quantity | theory (averaging) | simulation | unit |", "|---|---|---|---|"]
    lines.append(f"| lower edge of f2 | {avg.locked_range[0]:.4f} | {rng.locked_min:.4f} | Hz |")
    lines.append(f"| upper edge of f2 | {avg.locked_range[1]:.4f} | {rng.locked_max:.4f} | Hz |")
    lines.append(f"| theta at the centre | {avg.theta_center:.5f} | "
                 f"{lock.mean % (2 * math.pi):.5f} | rad |")
    lines.append(f"| sized motor's f2 | {avg.f_nominal:.4f} | "
                 f"{'inside' if avg.locked else 'outside'} the range | Hz |")
    return "\n".join(lines) + "\n"


def main() -> None:
    p = vs.preset("fig8")
    ref = simulate(p, t_end=40.0, events=(paper_kick(),))
    run = simulate_machine(load_machine(HERE / "paper-fig8.toml"), t_end=40.0,
                           events=(paper_kick(),))
    theta = 3 * run.coordinate("EB1.phi")[-1] - run.coordinate("EB2.phi")[-1]
    print("### paper-fig8\n\n| quantity | vibrosync.simulation | generated | unit |")
    print("|---|---|---|---|")
    print(f"| theta(40 s) | {float(ref.data.theta.values[-1]):.12f} | {theta:.12f} | rad |")
    print(f"| steps | {ref.stats.n_steps} | {run.stats.n_steps} | 1 |\n")
    for name in ("linear-screen", "circular-screen", "co-rotating-pair", "three-exciters"):
        print(report(name, load_machine(HERE / f"{name}.toml")))
    m = load_machine(HERE / "co-rotating-pair.toml")
    ex = (dataclasses.replace(m.exciters[0], at=(-1.4, 0.0)),
          dataclasses.replace(m.exciters[1], at=(1.4, 0.0)))
    print(report("co-rotating-pair far", m.replace(exciters=ex)))
    for name in ("two-to-one", "three-to-one"):
        print(ratio_report(name, load_machine(HERE / f"{name}.toml")))


if __name__ == "__main__":
    main()
