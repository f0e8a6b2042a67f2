"""The plan of a sweep: its lines, the points of each line in execution order, and the static
description of every point (:meth:`SweepPlan.spec`).

A *line* is a sequence of points run one after the other. In a continuation sweep (``along=``
an axis) each point starts from the final state of the previous point of its line; the lines
are the combinations of direction ("up": increasing values, "down": decreasing), seed and the
values of the other axes, and they run in parallel. In an independent (multi-start) sweep every
point is its own line. Initial conditions are drawn from ``numpy.random.default_rng(
SeedSequence([seed, ...line index]))``, so a sweep is reproducible point for point, whatever the
execution order.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..dynamics.chaos import chaos_task
from ..plugins import drive_frequency, kernel_metadata
from ..validation import ParameterError
from .spec import Sweep

__all__ = ["Line", "SweepPlan"]

_TWO_PI = 2.0 * math.pi


@dataclass
class Line:
    """One line of a sweep."""

    lid: tuple[int, ...]  # indices of (direction, seed, *others) or (seed, *axes)
    points: list[tuple[int, ...]]  # full indices, in execution order
    entropy: tuple[int, ...]
    pos: int = 0  # next point to run
    prev: dict[str, Any] | None = None  # the previous point's result (y_final, clock, status)


class SweepPlan:
    """The points of a sweep, their parameters, and the tasks that run them.

    Building the plan validates every point's parameters (and a given RK4 step) up front.

    Attributes
    ----------
    dims : tuple of str
        ``("direction", "seed", *other axes, along)`` for continuation, ``("seed", *axes)``
        otherwise.
    shape : tuple of int
    groups : ndarray, shape (*parameter shape, n_params)
        The parameter vector of every parameter point.
    lines : list of Line
    """

    def __init__(self, sweep: Sweep) -> None:
        if not isinstance(sweep, Sweep):
            raise ParameterError(f"sweep = {sweep!r:.80} is not a pipsym.sweep.Sweep")
        self.sweep = s = sweep
        self.kernel = s.kernel
        self.family = s.family
        names = s.axis_names
        if s.along is not None:
            others = [a for a in names if a != s.along]
            self.param_dims = (*others, s.along)
            self.dims = ("direction", "seed", *self.param_dims)
        else:
            self.param_dims = names
            self.dims = ("seed", *names)
        self.param_shape = tuple(s.axis(a).size for a in self.param_dims)
        lead = (len(s.directions), len(s.seeds)) if s.along is not None else (len(s.seeds),)
        self.shape = (*lead, *self.param_shape)
        self.n_lead = len(lead)
        self.groups = np.full((*self.param_shape, len(self.kernel.param_names)), np.nan)
        self.inputs: dict[tuple[int, ...], dict[str, float]] = {}
        self.errors: dict[tuple[int, ...], str] = {}
        for idx in np.ndindex(*self.param_shape):
            vals = {a: s.axis(a)[i] for a, i in zip(self.param_dims, idx, strict=True)}
            self.inputs[idx] = s.inputs(vals)
            try:
                self.groups[idx] = self._point_params(vals)
            except ParameterError as err:
                self.errors[idx] = str(err)
        if len(self.errors) == int(np.prod(self.param_shape)):
            raise ParameterError(next(iter(self.errors.values())))
        self.lines = self._lines()
        self.n_points = int(np.prod(self.shape))

    def _point_params(self, vals: dict[str, float]) -> np.ndarray:
        s = self.sweep
        p = s.params(vals)
        if not np.all(np.isfinite(p)):
            bad = [n for n, v in zip(self.kernel.param_names, p, strict=True) if not np.isfinite(v)]
            raise ParameterError(f"sweep point {', '.join(f'{k} = {v:g}' for k, v in vals.items())}"
                                 f": the parameters {', '.join(bad)} are not finite")
        if s.run.method == "rk4" and s.run.dt is not None:
            try:
                self.family.check_step(self.kernel, p, s.run.dt)
            except ParameterError as err:
                where = ", ".join(f"{k} = {v:g}" for k, v in vals.items())
                raise ParameterError(f"sweep point {where}: {err}") from None
        return p

    def _lines(self) -> list[Line]:
        s = self.sweep
        lines: list[Line] = []
        if s.along is not None:
            n_along = self.param_shape[-1]
            other_shape = self.param_shape[:-1]
            for di, d in enumerate(s.directions):
                order = range(n_along) if d == "up" else range(n_along - 1, -1, -1)
                for si, seed in enumerate(s.seeds):
                    for oidx in np.ndindex(*other_shape):
                        pts = [(di, si, *oidx, k) for k in order]
                        lines.append(Line((di, si, *oidx), pts, (seed, di, *oidx)))
        else:
            for si, seed in enumerate(s.seeds):
                for pidx in np.ndindex(*self.param_shape):
                    lines.append(Line((si, *pidx), [(si, *pidx)], (seed, *pidx)))
        return lines

    def params(self, index: tuple[int, ...]) -> np.ndarray:
        """The parameter vector of a point (full index)."""
        return self.groups[index[self.n_lead:]]

    def point_inputs(self, index: tuple[int, ...]) -> dict[str, float]:
        return self.inputs[index[self.n_lead:]]

    def coords(self) -> dict[str, Any]:
        s = self.sweep
        c: dict[str, Any] = {}
        if s.along is not None:
            c["direction"] = np.array(s.directions)
        c["seed"] = np.array(s.seeds, dtype=np.int64)
        for a in self.param_dims:
            c[a] = s.axis(a)
        return c

    def where(self, index: tuple[int, ...]) -> str:
        """A point's coordinates as text (``direction=up, seed=0, drive=1.5``)."""
        coords = self.coords()
        return ", ".join(f"{d}={coords[d][i]}" for d, i in zip(self.dims, index, strict=True))

    def _initial_state(self, p: np.ndarray, entropy: tuple[int, ...]) -> np.ndarray:
        s, k = self.sweep, self.kernel
        if s.start == "state":
            return np.array(s.y0, dtype=float)
        if s.start == "default":
            return self.family.default_state(k, p)
        rng = np.random.default_rng(np.random.SeedSequence([int(e) for e in entropy]))
        return self.family.random_state(k, p, rng)

    def spec(self, line: Line, k: int) -> tuple[tuple[int, ...], dict[str, Any]]:
        """The static description of point ``k`` of a line (everything but where it starts,
        which :func:`pipsym.sweep.point.start_task` derives from the previous point's
        result)."""
        s, r, kern, fam = self.sweep, self.sweep.run, self.kernel, self.family
        index = line.points[k]
        p = self.params(index)
        inp = self.point_inputs(index)
        error = self.errors.get(index[self.n_lead:])
        if error is not None:  # stored as failed (status -2) without running
            return index, self._invalid_spec(error, inp, p)
        T = fam.time_unit(kern, inp, p)
        om = drive_frequency(kern, p)
        p_prev = self.params(line.points[k - 1]) if k > 0 else p
        if r.poincare == "period" and om > 0:
            pc: tuple | None = ("period", _TWO_PI / om)
        elif r.poincare == "none":
            pc = None
        else:
            pc = ("section", s.section_state, r.section_direction)
        dt = r.dt
        if r.method == "rk4" and dt is None:
            dt = fam.default_dt(kern, p)
        drive = kernel_metadata(kern)["drive"] or {}
        spec = {
            "variant": s.variant, "p": np.array(p), "method": r.method, "dt": dt,
            "poincare": pc, "max_poincare": r.max_poincare, "dt_out": T / r.samples_per_period,
            "max_samples": r.max_samples, "spectra": s.spectra,
            "omega_unit": fam.frequency_unit(kern, inp, p), "omega_max": r.omega_max,
            "n_omega": r.n_omega, "n_peaks": r.n_peaks, "drive_frequency": om,
            "drive_angles": tuple(drive.get("angle_states", ())), "options": dict(r.options),
            "y_init": np.asarray(self._initial_state(p, line.entropy), dtype=float),
            "first": r.first * T, "transient": r.transient * T, "window": r.window * T,
            "p_prev": np.array(p_prev), "restart": r.restart_on_failure,
            "chaos": chaos_task(r.chaos, T),
        }
        return index, spec

    def _invalid_spec(self, error: str, inp: dict[str, float], p: np.ndarray) -> dict[str, Any]:
        s, r = self.sweep, self.sweep.run
        return {
            "variant": s.variant, "p": np.array(p), "error": error, "method": r.method,
            "dt": None, "poincare": None, "max_poincare": r.max_poincare, "dt_out": None,
            "max_samples": r.max_samples, "spectra": s.spectra, "omega_unit": 1.0,
            "omega_max": r.omega_max, "n_omega": r.n_omega, "n_peaks": r.n_peaks,
            "drive_frequency": 0.0, "drive_angles": (), "options": {},
            "y_init": np.full(self.kernel.n_states, np.nan), "first": 0.0, "transient": 0.0,
            "window": 0.0, "p_prev": np.array(p), "restart": True,
            "chaos": chaos_task(r.chaos, 1.0),
        }
