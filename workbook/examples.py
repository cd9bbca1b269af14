"""Parameter sets of the papers, loaded from ``data/`` with their provenance.

Each JSON file in ``data/`` stores ``{"value", "unit", "provenance"}`` per
parameter; the loaders here validate the fields and build the workbook
objects from them.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ._checks import check_finite_array, check_positive
from .impulse import ImpulseLaw
from .plants import DampedMass, PiecewiseConstantDamping

__all__ = ["DATA_DIR", "load_json", "NumericalExample", "numerical_example",
           "run_numerical_example", "summary_table", "format_table"]

#: Folder of the parameter files (``data/`` at the repository root).
DATA_DIR = Path(__file__).resolve().parent.parent / "data"


def load_json(name: str) -> dict:
    """Read ``data/<name>`` (a JSON file)."""
    path = DATA_DIR / name
    if not path.exists():
        raise ValueError(f"parameter file {path.name} not found in the data folder")
    with open(path, encoding="utf-8") as fh:
        return json.load(fh)


def _value(d: dict, key: str):
    try:
        return d[key]["value"]
    except (KeyError, TypeError):
        raise ValueError(f"parameter file lacks field {key!r} (with a 'value')") from None


@dataclass(frozen=True)
class NumericalExample:
    """Sec. III of Part I: plant, initial state, laws and their settings."""

    plant: DampedMass
    x0: np.ndarray
    alphas: tuple[float, ...]
    beta: float
    dt: float
    t_final: float
    v_stop_ideal: float
    v_stop_sampled: float
    x_deadband: float
    v_deadband: float
    settle_band: float
    provenance: dict

    def law(self, alpha: float, kind: str = "sampled", **overrides) -> ImpulseLaw:
        """The impulse law for ``alpha``; ``kind`` is ``"ideal"`` or ``"sampled"``
        (they differ in the stop threshold); keyword overrides replace fields."""
        if kind not in ("ideal", "sampled"):
            raise ValueError(f"kind must be 'ideal' or 'sampled', got {kind!r}")
        kw = dict(alpha=alpha, beta=self.beta,
                  v_stop=self.v_stop_ideal if kind == "ideal" else self.v_stop_sampled,
                  x_deadband=self.x_deadband, v_deadband=self.v_deadband)
        kw.update(overrides)
        return ImpulseLaw(**kw)


def numerical_example(path: str = "partI_numerical_example.json") -> NumericalExample:
    """Load the numerical example of Part I (Sec. III, Fig. 6)."""
    d = load_json(path)
    dm = d.get("damping")
    if not isinstance(dm, dict):
        raise ValueError("parameter file lacks field 'damping'")
    mean, amp = check_positive(dm["mean"], "damping.mean"), check_positive(dm["amplitude"], "damping.amplitude")
    period, step = check_positive(dm["period"], "damping.period"), check_positive(dm["step"], "damping.step")
    t_final = check_positive(_value(d, "t_final"), "t_final")
    profile = PiecewiseConstantDamping.staircase(
        lambda t: mean + amp * np.sin(2 * np.pi * t / period), t_final, step,
        description=f"D(t) = {mean:g} + {amp:g} sin(2 pi t / {period:g} s), held over {step * 1e3:g} ms steps")
    return NumericalExample(
        plant=DampedMass(profile, D_min=mean - amp, D_max=mean + amp),
        x0=check_finite_array(_value(d, "x0"), "x0", shape=(2,)),
        alphas=tuple(float(a) for a in _value(d, "alphas")),
        beta=check_positive(_value(d, "beta"), "beta"),
        dt=1.0 / check_positive(_value(d, "sample_rate"), "sample_rate"),
        t_final=t_final,
        v_stop_ideal=check_positive(_value(d, "v_stop_ideal"), "v_stop_ideal"),
        v_stop_sampled=check_positive(_value(d, "v_stop_sampled"), "v_stop_sampled"),
        x_deadband=check_positive(_value(d, "x_deadband"), "x_deadband", allow_zero=True),
        v_deadband=check_positive(_value(d, "v_deadband"), "v_deadband", allow_zero=True),
        settle_band=check_positive(_value(d, "settle_band"), "settle_band"),
        provenance={k: v.get("provenance", "") for k, v in d.items() if isinstance(v, dict)},
    )


def run_numerical_example(ex: NumericalExample | None = None, **law_overrides) -> dict:
    """Simulate the example for every alpha, ideal and sampled.

    Returns ``{(alpha, "ideal" | "sampled"): result}``. Keyword overrides
    replace fields of both laws (e.g. ``x_deadband=0`` to remove dead bands).
    """
    from .impulse import SampledImpulseController, simulate_ideal
    from .simulate import simulate_sampled
    ex = ex or numerical_example()
    out = {}
    for a in ex.alphas:
        out[(a, "ideal")] = simulate_ideal(ex.plant, ex.law(a, "ideal", **law_overrides), ex.x0, ex.t_final)
        ctrl = SampledImpulseController(ex.law(a, "sampled", **law_overrides), ex.dt)
        out[(a, "sampled")] = simulate_sampled(ex.plant, ctrl, ex.x0, ex.t_final, ex.dt)
    return out


def summary_table(results: dict, settle_band: float) -> list[dict]:
    """One row per result of :func:`run_numerical_example`: impulse counts,
    settling time (s) into ``|x| <= settle_band`` (m), final error (m), termination."""
    rows = []
    for (a, kind), r in results.items():
        rows.append({"alpha": a, "law": kind, "impulses": r.n_impulses,
                     "control (i)": r.count("i"), "control (ii)": r.count("ii"),
                     "settling time (s)": r.settling_time(settle_band),
                     "final |x| (m)": abs(float(r.final_state[0])),
                     "final |v| (m/s)": abs(float(r.final_state[1])),
                     "termination": r.termination})
    return rows


def format_table(rows: list[dict]) -> str:
    """Plain-text table of :func:`summary_table` rows (numbers to 3 significant digits)."""
    if not rows:
        return ""
    keys = list(rows[0])
    cells = [[k for k in keys]] + [[f"{r[k]:.3g}" if isinstance(r[k], float) else str(r[k])
                                    for k in keys] for r in rows]
    widths = [max(len(c[i]) for c in cells) for i in range(len(keys))]
    return "\n".join("  ".join(c[i].rjust(widths[i]) for i in range(len(keys))) for c in cells)
