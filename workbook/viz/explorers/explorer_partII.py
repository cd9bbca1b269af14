"""Part II explorer: LP sample time, design, stiffness and friction error (ipywidgets).

:class:`PartIIExplorer` (notebook 13) shows a minimum-time LP profile, its
exact stick-slip response on a plant with stiffness and friction errors,
and the spring twist after the profile ends.

Drawing. The figure (:func:`workbook.viz.explorers.explorer_figure.explorer_figure`,
Agg, no pyplot) is laid out once (constrained layout on the first draw, then
frozen). Everything an update changes (the torque, the two angles, the
twist, the stuck bands, the ``t_f`` lines, the profile's title) is left out
of a cached background (axes, ticks, labels, the other titles, the legend):
an update pastes the background and draws only them (above it, as a full
draw stacks them too), then encodes the PNG quickly
(:func:`~workbook.viz.explorers.explorer_figure.render_png`). The axis
limits stay put: the torque axis shows ``[0, Umax]`` (and 5 % on either
side), the angle and twist axes start with room for the responses at the
corners of the error sliders and only grow if a response leaves them; a
background is drawn anew, only for the panels whose limits changed, for
limits not seen among the last :attr:`PartIIExplorer.BACKGROUNDS_KEPT`.
The stuck bands of a panel are one
:class:`~matplotlib.collections.PolyCollection`.
"""
from __future__ import annotations

import collections
import html
import math

import numpy as np

from ...core.validate import check_choice, check_positive
from ..figures.style import COLORS, STYLE
from ...core.errors import SolverError
from .explorer_figure import explorer_figure, render_png
from .sliders import strict_control

__all__ = ["PartIIExplorer"]


def _grown(values, current=None) -> tuple[float, float]:
    """``current`` if it holds every value, else the limits of both padded by 5 % (limits only grow).

    The angle and twist axes keep one scale, so that a response that is
    twice as large looks twice as large, and a slider step seldom needs a
    new background.
    """
    lo, hi = float(np.min(values)), float(np.max(values))
    if current is not None:
        if current[0] <= lo and hi <= current[1]:
            return current
        lo, hi = min(lo, current[0]), max(hi, current[1])
    pad = 0.05 * (hi - lo if hi > lo else max(abs(hi), 1e-3))
    return (lo - pad, hi + pad)

#: rcParams of the explorer's figure: the notebook style with a legend as large as the other text
#: (the image is shown at its own size, 820 px: 10 pt is 11.4 px, 8 pt would be 9.1 px).
_RC = {**STYLE, "legend.fontsize": 10}


class PartIIExplorer:
    """Part II explorer: LP rest-to-rest profile, stick-slip response, residual vibration.

    Controls: sampling time ``T`` of the LP, design (nominal / robust),
    stiffness error and friction error of the simulated plant (the profile
    is designed for the nominal plant). Changing ``T`` or the design re-solves
    the minimum-time LP (:func:`workbook.partII.min_time`) with a per-solve time
    limit and a total budget, which the search itself keeps; below 5 ms the
    search starts at the boundary of a 5 ms search (``coarse_T``; the result is
    still proved to one sample). While it runs, the status line names each LP
    solved and a progress bar counts them. A search stopped by its budget is
    reported in the status line with the search's own words: with no feasible
    ``N`` found there is no profile (the figure is emptied, never a result
    shown), after one the best profile so far is shown, marked as an upper
    bound on the minimum time. Errors only re-simulate
    (:func:`workbook.partII.verify_profile`). Profiles are cached per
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
        PNG image (a snapshot: it does not change when the controls do later).
    profile : MinTimeResult or None
        The profile of the current ``(T, design)`` (None after a search that
        found no profile within its budget).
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
    #: Sampling time (s) of the coarse search that starts a search at a finer ``T``.
    COARSE_T = 0.005
    #: Points at which the exact simulation is drawn (over 1.3 s: about 1 ms apart).
    N_POINTS = 1200
    #: Backgrounds (one per set of axis limits) kept for pasting when limits come back.
    BACKGROUNDS_KEPT = 8

    def __init__(self, T: float = 0.005, design: str = "nominal", time_limit: float = 10.0,
                 budget: float = 30.0):
        import ipywidgets as w
        from ...partII import load_two_mass
        check_choice(T, self.T_CHOICES, "T (s)")
        check_choice(design, ("nominal", "robust"), "design")
        self.time_limit = check_positive(time_limit, "time_limit")
        self.budget = check_positive(budget, "budget")
        self.params = load_two_mass()
        self._cache = {}
        self._fig, self._bg, self._bg_key, self._cells = None, None, None, {}
        self._backgrounds = collections.OrderedDict()       # axis limits -> background pixels
        st = {"description_width": "120px"}
        self.controls = {
            "T": strict_control(w.Dropdown, "T", options=[(f"{t * 1e3:g} ms", t) for t in self.T_CHOICES], value=T,
                                description="LP sample T", style=st),
            "design": strict_control(w.ToggleButtons, "design", options=["nominal", "robust"], value=design,
                                     description="design", style=st),
            "k_err": strict_control(w.FloatSlider, "k_err", value=0.0, min=-30, max=30, step=1,
                                    description="stiffness error (%)", continuous_update=False, style=st),
            "f_err": strict_control(w.FloatSlider, "f_err", value=0.0, min=-30, max=30, step=1,
                                    description="friction error (%)", continuous_update=False, style=st),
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

        The status line says what is solved at once and then names each LP
        as it is decided; the progress bar counts the LP solves against an
        estimate (:attr:`PROGRESS_ESTIMATE`, raised when a search needs more)
        and is set to 100 % when the search ends, whatever the number of solves.
        """
        from ...partII import min_time
        key = (T, design)
        bar = self.progress
        if key not in self._cache:
            bar.bar_style, bar.value, bar.max = "info", 0, self.PROGRESS_ESTIMATE
            bar.description = "LP solves"
            coarse = self.COARSE_T if T < self.COARSE_T else None
            what = (f"solving the {design} LP for T = {T * 1e3:g} ms (a search at "
                    f"{self.COARSE_T * 1e3:g} ms first, then at {T * 1e3:g} ms)" if coarse else
                    f"solving the {design} LP for T = {T * 1e3:g} ms")
            self.status.value = f"<b>{what} …</b>"

            def tick(line):
                if bar.value + 1 >= bar.max:
                    bar.max = bar.max + self.PROGRESS_ESTIMATE // 2
                bar.value = bar.value + 1
                self.status.value = f"<b>{what} …</b> LP {bar.value}: {html.escape(line.strip())}"

            try:
                self._cache[key] = min_time(self.params, design=design, T=T, time_limit=self.time_limit,
                                            time_budget=self.budget, progress=tick, coarse_T=coarse)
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
        :attr:`profile`, :attr:`verification`, :attr:`stuck`, the image, the
        status line.

        Returns
        -------
        Verification or None
            The result of :func:`workbook.partII.verify_profile`; ``None``
            (with the search's message in the status line and an empty
            figure) when the search found no feasible profile within its
            time budget.
        """
        from ...partII import perturbed_plant, verify_profile
        c = {k: v.value for k, v in self.controls.items()}
        try:
            prof = self._profile(c["T"], c["design"])
        except SolverError as exc:
            self.profile, self.verification, self.stuck = None, None, []
            self.image.value = self._draw(None, None, [],
                                          f"{c['design']}, T = {c['T'] * 1e3:g} ms: no profile")
            self.status.value = (f"<b style='color:#c00000'>no profile: {html.escape(str(exc))}</b> "
                                 "(the figure is empty)")
            return None
        p = self.params
        plant = perturbed_plant(p, k_err=c["k_err"] / 100, f_err=c["f_err"] / 100)     # the sliders are in %
        v = verify_profile(p, prof.u, prof.T, t_after=0.5, plant=plant)
        self.profile, self.verification = prof, v
        self.stuck = self.stuck_phases(v)
        self.image.value = self._draw(prof, v, self.stuck, f"{prof.design} profile, T = {prof.T * 1e3:g} ms")
        self.status.value = self._info(prof, v, self.stuck)
        return v

    @staticmethod
    def _info(prof, v, stuck) -> str:
        """The status line (HTML) of a shown profile: search result, residual, final error, stuck phases.

        Stuck phases: how many bands, how many of them start before ``t_f``
        and how long mass 1 is stuck before ``t_f`` (a band across ``t_f``
        counted up to ``t_f``), and, if the last band lasts to the end of the
        simulation, where it starts.
        """
        before = [(a, min(b, v.t_f)) for a, b in stuck if a < v.t_f]
        held = stuck and stuck[-1][1] >= v.sim.t_final - 1e-9
        stopped = ("" if prof.stopped_by is None else
                   f"<b style='color:#c00000'>search stopped early ({html.escape(prof.stopped_by)}): "
                   "t_min is an upper bound</b>; ")
        bound = ("" if prof.stopped_by is None else
                 "; upper bound: the profile shown is feasible, a shorter one may exist")
        return stopped + (
            f"t_min = {prof.t_min:.3f} s ({prof.N} samples, {prof.n_solves} LP solves); "
            f"residual vibration after t_f: <b>{v.residual_after * 1e3:.2f} mrad</b>; "
            f"final error θ1: {v.final_error[0] * 1e3:+.2f} mrad; "
            f"mass 1 stuck (blue bands): {len(stuck)} "
            f"({len(before)} before t_f, {sum(b - a for a, b in before) * 1e3:.0f} ms before t_f"
            + (f"; held from t = {stuck[-1][0]:.3f} s to the end" if held else "") + ")" + bound)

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

    def _draw(self, prof, v, stuck, title: str) -> bytes:
        """Set the moving artists for a profile and its verification (None: empty), paste, draw, encode.

        The background is drawn (or pasted from the kept ones) only when the
        axis limits change; see the module docstring.
        """
        import matplotlib
        with matplotlib.rc_context(_RC):
            if self._fig is None:
                self._make_panels()
            L, bands = self._lines, self._bands
            if prof is None:
                for line in L.values():
                    line.set_data([], [])
                for band in bands:
                    band.set_verts([])
                for line in self._tf_lines:
                    line.set_visible(False)
                limits = self._bg_key or (1.3, self._torque_limits(), (0.0, 1.0), (-1.0, 1.0))
            else:
                t = np.linspace(0, v.sim.t_final, self.N_POINTS)
                xs = v.sim.evaluate(t)
                u = np.r_[prof.u, 0.0, 0.0] * 1e3                 # held to t_f, zero after it
                L["u"].set_data(np.r_[prof.t, v.t_f, v.sim.t_final], u)
                L["th1"].set_data(t, xs[0])
                L["th2"].set_data(t, xs[1])
                twist = (xs[1] - xs[0]) * 1e3
                L["twist"].set_data(t, twist)
                verts = [[(a, 0.0), (a, 1.0), (b, 1.0), (b, 0.0)] for a, b in stuck]
                for band in bands:
                    band.set_verts(verts)
                for line in self._tf_lines:
                    line.set_xdata([v.t_f, v.t_f])
                    line.set_visible(True)
                old = self._bg_key or (None, None) + self._envelope(prof)
                limits = (math.ceil(v.sim.t_final * 10 - 1e-9) / 10,
                          self._torque_limits(),
                          _grown(np.r_[xs[0], xs[1]], old[2]),
                          _grown(twist, old[3]))
            self._axes[0].title.set_text(title)
            self._background(limits)
            return render_png(self._fig, self._bg, self._dynamic)

    def _envelope(self, prof) -> tuple:
        """Angle and twist limits that hold the responses at the four corners of the error sliders.

        The first limits of the figure: with them the limits rarely change
        while the error sliders move (each change redraws a panel), and the
        same scale shows how much larger a response gets. Four exact
        simulations of ``prof``, once per explorer; the limits only grow
        later, when a response leaves them (:func:`_grown`).
        """
        from ...partII import perturbed_plant, verify_profile
        p, k, f = self.params, self.controls["k_err"], self.controls["f_err"]
        angle, twist = [], []
        for k_err in (k.min, k.max):
            for f_err in (f.min, f.max):
                sim = verify_profile(p, prof.u, prof.T, t_after=0.5,
                                     plant=perturbed_plant(p, k_err=k_err / 100, f_err=f_err / 100)).sim
                xs = sim.evaluate(np.linspace(0, sim.t_final, self.N_POINTS))
                angle.append(xs[:2].ravel())
                twist.append((xs[1] - xs[0]) * 1e3)
        return _grown(np.concatenate(angle)), _grown(np.concatenate(twist))

    def _torque_limits(self) -> tuple[float, float]:
        """Limits of the torque axis (mN m): the whole input range ``0 <= u <= Umax`` of eq. (8), fixed."""
        u_max = self.params.Umax * 1e3
        return (-0.05 * u_max, 1.05 * u_max)

    def _background(self, key) -> None:
        """Apply the axis limits ``key``; paste their kept background or draw it (and keep it).

        The moving artists are hidden while a background is drawn. The first
        background is a full draw (after one with everything shown, which
        makes the constrained layout, then frozen); a later one starts from the
        current background and redraws only the panels whose limits changed,
        each inside its own cell.
        """
        from .explorer_figure import redraw_cells
        if key == self._bg_key:
            return
        t_max, *ylims = key
        for ax, lim in zip(self._axes, ylims):
            ax.set_xlim(0.0, t_max)
            ax.set_ylim(*lim)
        fig = self._fig
        if key in self._backgrounds:
            self._backgrounds.move_to_end(key)
        else:
            if self._bg is None:
                fig.canvas.draw()                   # everything shown: the layout makes room for all of it
                fig.set_layout_engine("none")       # laid out once: no re-layout per update
            shown = [a.get_visible() for _, a in self._dynamic]
            for _, artist in self._dynamic:         # the background leaves the moving artists out
                artist.set_visible(False)
            try:
                if self._bg is None:
                    fig.canvas.draw()
                    self._cells = self._panel_cells()
                else:
                    old_t, *old_y = self._bg_key
                    stale = [i for i, (lim, old_lim) in enumerate(zip(ylims, old_y))
                             if t_max != old_t or lim != old_lim]
                    fig.canvas.restore_region(self._bg)
                    redraw_cells(fig, self._cells, dict(enumerate(self._axes)), stale)
            finally:
                for (_, artist), visible in zip(self._dynamic, shown):
                    artist.set_visible(visible)
        if key not in self._backgrounds:
            self._backgrounds[key] = fig.canvas.copy_from_bbox(fig.bbox)
            while len(self._backgrounds) > self.BACKGROUNDS_KEPT:
                self._backgrounds.popitem(last=False)
        self._bg, self._bg_key = self._backgrounds[key], key

    def _panel_cells(self) -> dict:
        """One cell per panel (pixels): split halfway between their tight boxes, below the legend."""
        from matplotlib.transforms import Bbox
        fig = self._fig
        r = fig.canvas.get_renderer()
        boxes = [ax.get_tightbbox(r) for ax in self._axes]
        top = fig.legends[0].get_window_extent(r).y0
        edges = [0.0] + [(a.x1 + b.x0) / 2 for a, b in zip(boxes, boxes[1:])] + [fig.bbox.width]
        return {i: Bbox([[edges[i], 0.0], [edges[i + 1], top]]) for i in range(len(boxes))}

    def _make_panels(self) -> None:
        """Make the figure, its three panels, the moving artists and the figure legend (above the panels)."""
        from matplotlib.collections import PolyCollection
        from matplotlib.lines import Line2D
        from matplotlib.patches import Patch
        fig = explorer_figure((10.0, 5.0), 82)
        fig.get_layout_engine().set(w_pad=0.08)      # room for wider tick labels: the layout is frozen
        axes = fig.subplots(1, 3)
        ax_u, ax_x, ax_d = axes
        # the moving artists lie above the grid, spines and ticks (z-order 2.5): a full draw
        # (savefig, display) stacks them as the blitted updates do, on top of the background
        band_style = dict(facecolor=COLORS["region"], alpha=0.5, linewidth=0, zorder=3.0)
        self._bands = [ax.add_collection(PolyCollection([], transform=ax.get_xaxis_transform(),
                                                        gid="stuck", **band_style))
                       for ax in (ax_x, ax_d)]
        self._lines = {"u": ax_u.plot([], [], drawstyle="steps-post", color=COLORS["third"], zorder=3.1)[0],
                       "th1": ax_x.plot([], [], color=COLORS["main"], zorder=3.1)[0],
                       "th2": ax_x.plot([], [], color=COLORS["second"], zorder=3.1)[0],
                       "twist": ax_d.plot([], [], color=COLORS["impulse_ii"], zorder=3.1)[0]}
        tf_style = dict(color="k", lw=0.8, ls="--", zorder=3.2)
        self._tf_lines = [ax.axvline(0.0, gid="tf", **tf_style) for ax in axes]
        # purple is the spring twist here and in the 3-D scene (its needle), light blue "mass 1 stuck" in both
        self._dynamic = (list(zip((ax_x, ax_d), self._bands))
                         + [(ax_u, self._lines["u"]), (ax_x, self._lines["th1"]), (ax_x, self._lines["th2"]),
                            (ax_d, self._lines["twist"])]
                         + list(zip(axes, self._tf_lines)) + [(ax_u, ax_u.title)])
        for ax in axes:
            ax.set_xlabel("time t (s)")
        ax_u.set_ylabel("torque u (mN m)")
        ax_x.set_ylabel("angle (rad)")
        ax_d.set_ylabel("spring twist θ2 − θ1 (mrad)")
        ax_u.set_title(" ", y=1.0)        # placed by hand: matplotlib would move a hidden title off the figure
        ax_x.set_title("response on the exact plant")
        ax_d.set_title("residual vibration after t_f")
        handles = [Line2D([], [], color=COLORS["main"], label="θ1 (motor, mass 1)"),
                   Line2D([], [], color=COLORS["second"], label="θ2 (load)"),
                   Patch(label="mass 1 stuck", **{k: v for k, v in band_style.items() if k != "zorder"}),
                   Line2D([], [], label="t_f (end of the profile)", **tf_style)]
        fig.legend(handles=handles, loc="outside upper center", ncols=4, frameon=False)
        self._fig = self.figure = fig
        self._axes = axes

    def _ipython_display_(self):
        from IPython.display import display
        display(self.widget)
