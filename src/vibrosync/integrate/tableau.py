"""The DOP853 tableau: one copy, vendored, checked on import.

The explicit Runge-Kutta pair of order 8(5,3) of Dormand and Prince with the 7th-order
dense output of Hairer, Norsett and Wanner (*Solving Ordinary Differential Equations I*,
2nd ed., Springer 1993, Sec. II.5 and II.10; their Fortran code DOP853).  The numbers are
those of SciPy's ``scipy/integrate/_ivp/dop853_coefficients.py`` (BSD-3-Clause, copyright
the SciPy developers), printed here to full double precision so that nothing depends on
a private SciPy module; :func:`check` verifies the order conditions that a typo would
break.

Layout (as SciPy's): stages 0-11 advance the step, stage 12 is f(t + h, y_new) (first
same as last), stages 13-15 feed the dense output.  ``A[s, :s]`` are the stage weights,
``B`` the 8th-order solution weights, ``E5``/``E3`` the 5th- and 3rd-order error
estimators (13 entries, the last on stage 12), ``D`` (4 x 16) the dense-output
coefficients.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["ButcherTableau", "DOP853", "check"]

N_STAGES = 12  #: stages of one step
N_STAGES_EXTENDED = 16  #: with the first-same-as-last stage and the three dense-output stages
INTERPOLATOR_POWER = 7  #: degree of the dense output

_A_ROWS = (
    (),
    (0.05260015195876773,),
    (0.0197250569845379, 0.0591751709536137),
    (0.02958758547680685, 0.0, 0.08876275643042054),
    (0.2413651341592667, 0.0, -0.8845494793282861, 0.924834003261792),
    (0.037037037037037035, 0.0, 0.0, 0.17082860872947386, 0.12546768756682242),
    (0.037109375, 0.0, 0.0, 0.17025221101954405, 0.06021653898045596, -0.017578125),
    (
        0.03709200011850479,
        0.0,
        0.0,
        0.17038392571223998,
        0.10726203044637328,
        -0.015319437748624402,
        0.008273789163814023,
    ),
    (
        0.6241109587160757,
        0.0,
        0.0,
        -3.3608926294469414,
        -0.868219346841726,
        27.59209969944671,
        20.154067550477894,
        -43.48988418106996,
    ),
    (
        0.47766253643826434,
        0.0,
        0.0,
        -2.4881146199716677,
        -0.590290826836843,
        21.230051448181193,
        15.279233632882423,
        -33.28821096898486,
        -0.020331201708508627,
    ),
    (
        -0.9371424300859873,
        0.0,
        0.0,
        5.186372428844064,
        1.0914373489967295,
        -8.149787010746927,
        -18.52006565999696,
        22.739487099350505,
        2.4936055526796523,
        -3.0467644718982196,
    ),
    (
        2.273310147516538,
        0.0,
        0.0,
        -10.53449546673725,
        -2.0008720582248625,
        -17.9589318631188,
        27.94888452941996,
        -2.8589982771350235,
        -8.87285693353063,
        12.360567175794303,
        0.6433927460157636,
    ),
    (
        0.054293734116568765,
        0.0,
        0.0,
        0.0,
        0.0,
        4.450312892752409,
        1.8915178993145003,
        -5.801203960010585,
        0.3111643669578199,
        -0.1521609496625161,
        0.20136540080403034,
        0.04471061572777259,
    ),
    (
        0.056167502283047954,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.25350021021662483,
        -0.2462390374708025,
        -0.12419142326381637,
        0.15329179827876568,
        0.00820105229563469,
        0.007567897660545699,
        -0.008298,
    ),
    (
        0.03183464816350214,
        0.0,
        0.0,
        0.0,
        0.0,
        0.028300909672366776,
        0.053541988307438566,
        -0.05492374857139099,
        0.0,
        0.0,
        -0.00010834732869724932,
        0.0003825710908356584,
        -0.00034046500868740456,
        0.1413124436746325,
    ),
    (
        -0.42889630158379194,
        0.0,
        0.0,
        0.0,
        0.0,
        -4.697621415361164,
        7.683421196062599,
        4.06898981839711,
        0.3567271874552811,
        0.0,
        0.0,
        0.0,
        -0.0013990241651590145,
        2.9475147891527724,
        -9.15095847217987,
    ),
)
_C = (
    0.0,
    0.05260015195876773,
    0.0789002279381516,
    0.1183503419072274,
    0.2816496580927726,
    0.3333333333333333,
    0.25,
    0.3076923076923077,
    0.6512820512820513,
    0.6,
    0.8571428571428571,
    1.0,
    1.0,
    0.1,
    0.2,
    0.7777777777777778,
)
#: the solution's weights are row 12 of A (stage 12 is f(t + h, y_new): first same as last)
_B = _A_ROWS[N_STAGES]
#: the 3rd-order estimator is B minus the 3rd-order weights (Hairer's BHH, non-zero on
#: stages 0, 8 and 11): B's entries except there (the differences as SciPy prints them)
_E3 = tuple({0: -0.18980075407240762, 8: -0.4226823213237919,
             11: 0.02265179219836082}.get(m, w) for m, w in enumerate(_B + (0.0,)))
_E5 = (
    0.01312004499419488,
    0.0,
    0.0,
    0.0,
    0.0,
    -1.2251564463762044,
    -0.4957589496572502,
    1.6643771824549864,
    -0.35032884874997366,
    0.3341791187130175,
    0.08192320648511571,
    -0.022355307863886294,
    0.0,
)
_D = (
    (
        -8.428938276109013,
        0.0,
        0.0,
        0.0,
        0.0,
        0.5667149535193777,
        -3.0689499459498917,
        2.38466765651207,
        2.117034582445028,
        -0.871391583777973,
        2.2404374302607883,
        0.6315787787694688,
        -0.08899033645133331,
        18.148505520854727,
        -9.194632392478356,
        -4.436036387594894,
    ),
    (
        10.427508642579134,
        0.0,
        0.0,
        0.0,
        0.0,
        242.28349177525817,
        165.20045171727028,
        -374.5467547226902,
        -22.113666853125306,
        7.733432668472264,
        -30.674084731089398,
        -9.332130526430229,
        15.697238121770845,
        -31.139403219565178,
        -9.35292435884448,
        35.81684148639408,
    ),
    (
        19.985053242002433,
        0.0,
        0.0,
        0.0,
        0.0,
        -387.0373087493518,
        -189.17813819516758,
        527.8081592054236,
        -11.57390253995963,
        6.8812326946963,
        -1.0006050966910838,
        0.7777137798053443,
        -2.778205752353508,
        -60.19669523126412,
        84.32040550667716,
        11.99229113618279,
    ),
    (
        -25.69393346270375,
        0.0,
        0.0,
        0.0,
        0.0,
        -154.18974869023643,
        -231.5293791760455,
        357.6391179106141,
        93.40532418362432,
        -37.45832313645163,
        104.0996495089623,
        29.8402934266605,
        -43.53345659001114,
        96.32455395918828,
        -39.17726167561544,
        -149.72683625798564,
    ),
)


@dataclass(frozen=True, eq=False)
class ButcherTableau:
    """An explicit Runge-Kutta tableau with error estimators and dense output (arrays are
    C-contiguous float64, read-only)."""

    A: np.ndarray  #: (16, 16) stage weights, strictly lower triangular
    B: np.ndarray  #: (12,) weights of the solution
    C: np.ndarray  #: (16,) nodes
    E3: np.ndarray  #: (13,) 3rd-order error estimator
    E5: np.ndarray  #: (13,) 5th-order error estimator
    D: np.ndarray  #: (4, 16) dense-output coefficients
    order: int  #: order of the solution
    error_estimator_order: int  #: the error estimate behaves like h^(order + 1)


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=np.float64)
    a.setflags(write=False)
    return a


def _build() -> ButcherTableau:
    A = np.zeros((N_STAGES_EXTENDED, N_STAGES_EXTENDED))
    for i, row in enumerate(_A_ROWS):
        A[i, : len(row)] = row
    return ButcherTableau(
        A=_frozen(A),
        B=_frozen(np.array(_B)),
        C=_frozen(np.array(_C)),
        E3=_frozen(np.array(_E3)),
        E5=_frozen(np.array(_E5)),
        D=_frozen(np.array(_D)),
        order=8,
        error_estimator_order=7,
    )


def check(tab: ButcherTableau, tol: float = 1e-14) -> None:
    """Raise AssertionError unless the tableau satisfies the consistency conditions.

    sum(B) = 1 (consistency), row sums of A equal C (every stage at its node), B C^k =
    1/(k+1) for k < 8 (the quadrature conditions of order 8, Hairer-Norsett-Wanner
    Sec. II.2), and the error estimators weigh a constant derivative with zero (they are
    differences of two solutions).
    """
    n = N_STAGES
    assert abs(float(np.sum(tab.B)) - 1.0) < tol, "sum(B) != 1"
    assert np.allclose(tab.A.sum(axis=1), tab.C, rtol=0, atol=tol), "row sums of A != C"
    for k in range(tab.order):
        got = float(np.dot(tab.B, tab.C[:n] ** k))
        assert abs(got - 1.0 / (k + 1)) < 1e-13, f"B C^{k} = {got} != 1/{k + 1}"
    assert abs(float(np.sum(tab.E5))) < tol and abs(float(np.sum(tab.E3))) < tol


#: The DOP853 tableau (checked on import).
DOP853 = _build()
check(DOP853)
