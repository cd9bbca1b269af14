"""One sampled-data simulator for every plant and controller.

A controller is any callable ``controller(t, x) -> u`` (optionally with a
``reset()`` method, an ``events`` list and a ``termination`` string); it is
called once per sample with the sampled state and its output is held over the
sample (zero-order hold). The plant advances with its own :meth:`Plant.step`,
exact for the linear plants. This mirrors a real-time loop: the same code runs
against any plant of :mod:`workbook.plants`.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ._checks import check_positive
from .plants import Plant

__all__ = ["SampledResult", "simulate_sampled"]


@dataclass
class SampledResult:
    """Result of :func:`simulate_sampled`.

    Attributes
    ----------
    t : ndarray, shape (N+1,)
        Sample times (s).
    x : ndarray, shape (n_states, N+1)
        States at the sample times (units: ``plant.state_units``).
    u : ndarray, shape (N,)
        Input held over ``[t[k], t[k+1])`` (unit: ``plant.input_unit``).
    events : list
        The controller's recorded events (e.g. :class:`workbook.impulse.Impulse`).
    termination : str
        The controller's termination reason (``"t_final"`` if it has none).
    """

    plant: Plant
    dt: float
    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    events: list = field(default_factory=list)
    termination: str = "t_final"

    @property
    def n_impulses(self) -> int:
        """Number of recorded events."""
        return len(self.events)

    def count(self, control: str) -> int:
        """Number of events whose ``control`` attribute equals ``control``."""
        return sum(1 for e in self.events if getattr(e, "control", None) == control)

    @property
    def final_state(self) -> np.ndarray:
        """State at the last sample."""
        return self.x[:, -1].copy()

    def settling_time(self, band: float) -> float:
        """Last sample time (s) after which ``|x[0]| <= band`` holds; ``nan`` if never."""
        out = np.abs(self.x[0]) > band
        if out[-1]:
            return float("nan")
        return float(self.t[np.nonzero(out)[0][-1] + 1]) if out.any() else 0.0


def simulate_sampled(plant: Plant, controller, x0, t_final: float, dt: float) -> SampledResult:
    """Run ``controller`` against ``plant`` in a sampled loop.

    Parameters
    ----------
    plant : Plant
    controller : callable ``(t, x) -> u``
        Called at every sample time with the plant state; ``reset()`` is called
        first if it exists.
    x0 : array_like, shape (plant.n_states,)
        Initial state.
    t_final : float
        Duration (s), > 0. The number of samples is ``round(t_final / dt)``.
    dt : float
        Sample time (s), > 0.

    Returns
    -------
    SampledResult
    """
    if not isinstance(plant, Plant):
        raise ValueError("plant must be a workbook.plants.Plant")
    x = plant.check_state(x0)
    t_final = check_positive(t_final, "t_final")
    dt = check_positive(dt, "dt")
    n = int(round(t_final / dt))
    if n < 1:
        raise ValueError(f"t_final / dt must give at least one sample (t_final={t_final}, dt={dt})")
    if hasattr(controller, "reset"):
        controller.reset()
    xs = np.empty((n + 1, plant.n_states))
    us = np.empty(n)
    xs[0] = x
    step = plant.step
    for k in range(n):
        t = k * dt
        u = controller(t, x)
        us[k] = u
        x = step(t, x, u, dt)
        xs[k + 1] = x
    if not np.all(np.isfinite(xs)):
        raise FloatingPointError("the simulation produced non-finite states")
    return SampledResult(plant, dt, dt * np.arange(n + 1), xs.T.copy(), us,
                         list(getattr(controller, "events", [])),
                         getattr(controller, "termination", "t_final"))
