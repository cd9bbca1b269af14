"""Part II explorer: LP sample time, design, stiffness and friction error (ipywidgets)."""
from __future__ import annotations

import html
import io

import numpy as np

from ...core.validate import check_positive
from ..figures.style import COLORS, STYLE
from ...core.errors import ParameterError, SolverError

__all__ = ["PartIIExplorer"]


class PartIIExplorer:
    """Part II explorer: LP rest-to-rest profile, stick-slip response, residual vibration.

    Controls: sampling time ``T`` of the LP, design (nominal / robust),
    stiffness error and friction error of the simulated plant (the profile
    is designed for the nominal plant). Changing ``T`` or the design re-solves
    the minimum-time LP (:func:`workbook.partII.min_time`) with a per-solve time
    limit and a total budget, which the search itself keeps; a progress bar
    counts the LP solves. A search stopped by its budget is reported in the
    status line with the search's own words: with no feasible ``N`` found
    there is no profile (never a result shown), after one the best profile so
    far is shown, marked as an upper bound on the minimum time. Errors only
    re-simulate (:func:`workbook.partII.verify_profile`). Profiles are cached per
    ``(T, design)``.

    Parameters
    ----------
    T : float
        Initial LP sampling time (s), one of 0.005, 0.002, 0.001.
    design : {"nominal", "robust"}
    time_limit : float
        Time limit of each LP solve (s), > 0.
    budget : float
        Wall-time budget of one minimum-time search (s), > 0.

    Attributes
    ----------
    widget : ipywidgets.VBox
        Display this (it is also the explorer's ``_ipython_display_``).
    figure : matplotlib.figure.Figure
        The figure of the last update; displayed in a notebook it shows as a
        PNG image.
    profile : MinTimeResult
        The profile of the current ``(T, design)``.
    verification : Verification or None
        Its exact simulation on the plant with the current errors (None after
        a search that found no profile within its budget).
    stuck : list of (float, float)
        Where mass 1 sticks (s), :meth:`stuck_phases`: the blue bands of the
        figure and the count of the info line.
    """

    T_CHOICES = (0.005, 0.002, 0.001)
    #: Expected number of LP solves of one search (the bar's initial length).
    PROGRESS_ESTIMATE = 20

    def __init__(self, T: float = 0.005, design: str = "nominal", time_limit: float = 10.0,
                 budget: float = 30.0):
        import ipywidgets as w
        from ...partII import load_two_mass
        if T not in self.T_CHOICES:
            raise ParameterError(f"T must be one of {self.T_CHOICES} s, got {T!r}")
        if design not in ("nominal", "robust"):
            raise ParameterError(f"design must be 'nominal' or 'robust', got {design!r}")
        self.time_limit = check_positive(time_limit, "time_limit")
        self.budget = check_positive(budget, "budget")
        self.params = load_two_mass()
        self._cache = {}
        st = {"description_width": "120px"}
        self.controls = {
            "T": w.Dropdown(options=[(f"{t * 1e3:g} ms", t) for t in self.T_CHOICES], value=T,
                            description="LP sample T", style=st),
            "design": w.ToggleButtons(options=["nominal", "robust"], value=design,
                                      description="design", style=st),
            "k_err": w.FloatSlider(value=0.0, min=-30, max=30, step=1, description="stiffness error (%)",
                                   continuous_update=False, style=st),
            "f_err": w.FloatSlider(value=0.0, min=-30, max=30, step=1, description="friction error (%)",
                                   continuous_update=False, style=st),
        }
        self.progress = w.IntProgress(value=0, min=0, max=self.PROGRESS_ESTIMATE,
                                      description="LP solves", style=st)
        self.status = w.HTML()
        self.image = w.Image(format="png", layout=w.Layout(width="820px"))
        for c in self.controls.values():
            c.observe(lambda _change: self.update(), names="value")
        self.widget = w.VBox([w.HBox([w.VBox([self.controls["T"], self.controls["design"]]),
                                      w.VBox([self.controls["k_err"], self.controls["f_err"]])]),
                              w.HBox([self.progress, self.status]), self.image])
        self.widget.add_class("workbook-explorer-partII")
        self.update()

    def _profile(self, T: float, design: str):
        """The cached minimum-time profile for ``(T, design)``; solved (with progress) if new.

        The progress bar counts the LP solves against an estimate
        (:attr:`PROGRESS_ESTIMATE`, raised when a search needs more) and is
        set to 100 % when the search ends, whatever the number of solves.
        """
        from ...partII import min_time
        key = (T, design)
        bar = self.progress
        if key not in self._cache:
            bar.bar_style, bar.value, bar.max = "info", 0, self.PROGRESS_ESTIMATE
            bar.description = "LP solves"
            self.status.value = f"<b>solving the {design} LP for T = {T * 1e3:g} ms …</b>"

            def tick(line):
                if bar.value + 1 >= bar.max:
                    bar.max = bar.max + self.PROGRESS_ESTIMATE // 2
                bar.value = bar.value + 1

            try:
                self._cache[key] = min_time(self.params, design=design, T=T, time_limit=self.time_limit,
                                            time_budget=self.budget, progress=tick)
            except SolverError:                  # the budget (or the limits) left no feasible N
                bar.bar_style = "danger"
                raise
        res = self._cache[key]
        n = max(res.n_solves, 1)
        bar.max = n        # a finished search shows a full bar (value is clipped to max)
        bar.value = n
        bar.bar_style = "warning" if res.stopped_by else "success"
        bar.description = f"{res.n_solves} LP solves"
        return res

    def update(self):
        """Re-solve if needed, re-simulate, redraw; returns the Verification (None: no profile in the budget).

        The minimum-time profile for the chosen ``T`` and design comes from
        the cache or is solved (:meth:`_profile`); it is verified on the exact
        plant with the stiffness ``k`` and both friction levels ``fc``, ``fs``
        scaled by the error sliders (%), 0.5 s after ``t_f``. Sets
        :attr:`profile`, :attr:`verification`, :attr:`stuck`, the image and
        the status line.

        Returns
        -------
        Verification or None
            The result of :func:`workbook.partII.verify_profile`; ``None``
            (with the search's message in the status line) when the search
            found no feasible profile within its time budget.
        """
        from ...partII import perturbed_plant, verify_profile
        c = {k: v.value for k, v in self.controls.items()}
        try:
            prof = self._profile(c["T"], c["design"])
        except SolverError as exc:
            self.status.value = f"<b style='color:#c00000'>no profile: {html.escape(str(exc))}</b>"
            self.verification = None
            return None
        p = self.params
        plant = perturbed_plant(p, k_err=c["k_err"] / 100, f_err=c["f_err"] / 100)     # the sliders are in %
        v = verify_profile(p, prof.u, prof.T, t_after=0.5, plant=plant)
        self.profile, self.verification = prof, v
        self.stuck = self.stuck_phases(v)
        self.image.value = self._draw(prof, v, self.stuck)
        before = [(a, b) for a, b in self.stuck if a < v.t_f]
        rest = [a for a, b in self.stuck if a >= v.t_f]
        stopped = ("" if prof.stopped_by is None else
                   f"<b style='color:#c00000'>search stopped early ({html.escape(prof.stopped_by)}): "
                   "t_min is an upper bound</b>; ")
        self.status.value = stopped + (
            f"t_min = {prof.t_min:.3f} s ({prof.N} samples, {prof.n_solves} LP solves); "
            f"residual vibration after t_f: <b>{v.residual_after * 1e3:.2f} mrad</b>; "
            f"final error θ1: {v.final_error[0] * 1e3:+.2f} mrad; "
            f"mass 1 stuck (blue bands): {len(self.stuck)} "
            f"({len(before)} before t_f, {sum(b - a for a, b in before) * 1e3:.0f} ms"
            + (f"; at rest from t = {rest[0]:.3f} s" if rest else "") + ")")
        return v

    @staticmethod
    def stuck_phases(v) -> list[tuple[float, float]]:
        """Where mass 1 sticks in the simulation ``v.sim`` (s): what the blue bands and the info line show.

        Parameters
        ----------
        v : Verification
            Result of :func:`workbook.partII.verify_profile`.

        Returns
        -------
        list of (float, float)
            Stuck intervals ``(start, end)`` in s over the whole simulated time,
            before and after ``t_f`` (after it, mass 1 comes to rest held by
            friction).
        """
        return list(v.sim.stuck_intervals())

    def _draw(self, prof, v, stuck) -> bytes:
        """Redraw the three panels for a profile and its verification; return the PNG.

        The figure, its axes, labels and legend are made once; later calls only
        replace the data of the lines and the stuck bands and rescale the axes
        (a new figure per slider step cost most of the step's time).
        """
        import matplotlib
        with matplotlib.rc_context(STYLE):
            if getattr(self, "_panels", None) is None:
                self._panels = self._make_panels()
            fig, (ax_u, ax_x, ax_d), lines = self._panels
            t = np.linspace(0, v.sim.t_final, 1500)
            xs = v.sim.evaluate(t)
            lines["u"].set_data(prof.t, prof.u * 1e3)
            lines["th1"].set_data(t, xs[0])
            lines["th2"].set_data(t, xs[1])
            lines["twist"].set_data(t, (xs[1] - xs[0]) * 1e3)
            for artist in [a for ax in (ax_x, ax_d) for a in ax.patches + ax.lines if a.get_gid() in ("stuck", "tf")]:
                artist.remove()
            for a, b in stuck:
                for ax in (ax_x, ax_d):
                    ax.axvspan(a, b, color=COLORS["region"], alpha=0.5, lw=0, gid="stuck")
            for ax in (ax_x, ax_d):
                ax.axvline(v.t_f, color="k", lw=0.6, ls="--", gid="tf")
            for ax in (ax_u, ax_x, ax_d):
                ax.relim()
                ax.autoscale_view()
            ax_u.set_title(f"{prof.design} profile, T = {prof.T * 1e3:g} ms")
            self.figure = fig
            buf = io.BytesIO()
            fig.canvas.print_png(buf)
        return buf.getvalue()

    @staticmethod
    def _make_panels():
        from .explorer_figure import explorer_figure
        fig = explorer_figure((10.0, 5.0), 82)
        ax_u, ax_x, ax_d = fig.subplots(1, 3)
        lines = {"u": ax_u.plot([], [], drawstyle="steps-post", color=COLORS["main"])[0],
                 "th1": ax_x.plot([], [], color=COLORS["main"], label="θ1 (motor)")[0],
                 "th2": ax_x.plot([], [], color=COLORS["second"], label="θ2 (load)")[0],
                 "twist": ax_d.plot([], [], color=COLORS["third"])[0]}
        ax_u.set_xlabel("time t (s)")
        ax_u.set_ylabel("torque u (mN m)")
        for ax in (ax_x, ax_d):
            ax.set_xlabel("time t (s)")
        ax_x.set_ylabel("angle (rad)")
        ax_x.legend(loc="lower right")
        ax_x.set_title("response (blue bands: mass 1 stuck)")
        ax_d.set_ylabel("spring twist θ2 − θ1 (mrad)")
        ax_d.set_title("residual vibration after t_f (dashed)")
        return fig, (ax_u, ax_x, ax_d), lines

    def _ipython_display_(self):
        from IPython.display import display
        display(self.widget)
