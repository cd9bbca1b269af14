"""One sampled-data simulator for every plant and controller.

A controller is any callable ``controller(t, x) -> u`` (optionally with a
``reset()`` method, an ``events`` list and a ``termination`` string); it is
called once per sample with the sampled state and its output is held over the
sample (zero-order hold). The plant advances with its own :meth:`Plant.step`,
exact for the linear plants. This mirrors a real-time loop: the same code runs
against any :class:`~workbook.core.plant.Plant`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .errors import ParameterError, ParameterTypeError, SimulationError
from .plant import Plant
from .result import TimeResponse
from .validate import check_positive

__all__ = ["MAX_SAMPLES", "SampledResult", "simulate_sampled"]

#: Largest number of samples one simulation may take: about 160 MB of states for 4 states and, at the
#: 1.6-3 microseconds per sample of the Python loop, 8-15 s (50 million took over 70 s).
MAX_SAMPLES = 5_000_000


@dataclass
class SampledResult(TimeResponse):
    """Result of :func:`simulate_sampled`.

    Between samples :meth:`evaluate` interpolates linearly (the samples are
    what a sampled loop knows).

    Attributes
    ----------
    plant : Plant
        The simulated plant.
    dt : float
        Sample time (s).
    t : ndarray, shape (N+1,)
        Sample times (s).
    x : ndarray, shape (n_states, N+1)
        States at the sample times (units: ``plant.state_units``).
    u : ndarray, shape (N,)
        Input held over ``[t[k], t[k+1])`` (unit: ``plant.input_unit``).
    events : list
        The controller's recorded events (e.g. :class:`workbook.partI.Impulse`).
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
    def t_final(self) -> float:
        """Time of the last sample (s)."""
        return float(self.t[-1])

    def evaluate(self, t) -> np.ndarray:
        """States at times ``t`` (s), interpolated linearly between samples.

        Parameters
        ----------
        t : float or array_like
            Times inside ``[t[0], t_final]`` (s).

        Returns
        -------
        ndarray
            Shape ``(n_states,)`` for a scalar ``t``, ``(n_states, len(t))`` otherwise.

        Raises
        ------
        ParameterError
            If a time is not finite or lies outside ``[t[0], t_final]``.
        """
        scalar = np.ndim(t) == 0
        tt = self._check_times(t)
        out = np.vstack([np.interp(tt, self.t, xi) for xi in self.x])
        return out[:, 0] if scalar else out

    #: Settle on the samples only (see :meth:`TimeResponse.settling_time`).
    settle_grid = 0


def simulate_sampled(plant: Plant, controller, x0, t_final: float, dt: float) -> SampledResult:
    """Run ``controller`` against ``plant`` in a sampled loop.

    Parameters
    ----------
    plant : Plant
        The plant; it advances with its own :meth:`Plant.step`.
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
        Samples, inputs and the controller's events.

    Raises
    ------
    ParameterError
        If ``t_final / dt`` exceeds :data:`MAX_SAMPLES`, or the controller has
        a sample time ``dt`` of its own that differs from ``dt``.
    SimulationError
        If the states become non-finite.
    """
    if not isinstance(plant, Plant):
        raise ParameterTypeError(f"plant must be a workbook Plant, got {type(plant).__name__}")
    if not callable(controller):
        raise ParameterTypeError(f"controller must be callable (t, x) -> u, got {type(controller).__name__}")
    x = plant.check_state(x0)
    t_final = check_positive(t_final, "t_final")
    dt = check_positive(dt, "dt")
    ratio = t_final / dt
    if not ratio <= MAX_SAMPLES:
        raise ParameterError(f"t_final / dt must be <= {MAX_SAMPLES:.0e} samples (memory and time budget), "
                             f"got {ratio:.3g} (t_final={t_final} s, dt={dt} s)")
    ctrl_dt = getattr(controller, "dt", None)
    if ctrl_dt is not None and not math.isclose(float(ctrl_dt), dt, rel_tol=1e-9):
        raise ParameterError(f"dt must equal the controller's sample time {ctrl_dt} s (its pulses have the "
                             f"area of one controller sample), got {dt}")
    n = int(round(ratio))
    if n < 1:
        raise ParameterError(f"t_final / dt must give at least one sample (t_final={t_final}, dt={dt})")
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
        raise SimulationError("the simulation produced non-finite states")
    return SampledResult(plant, dt, dt * np.arange(n + 1), xs.T.copy(), us,
                         list(getattr(controller, "events", [])),
                         getattr(controller, "termination", "t_final"))
