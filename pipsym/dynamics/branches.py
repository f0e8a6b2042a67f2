"""Branches of periodic orbits as xarray Datasets (Zarr/NetCDF), and their plot.

Dataset layout (same style as the sweep stores: one row per point, named coordinates):

- dimension ``point`` with coordinates ``<param>`` (the continuation parameter), ``s``
  (arclength) and ``label`` ("" or the special-point kind);
- ``period``, ``stable`` (bool), ``n_unstable``, ``max_multiplier`` (largest nontrivial |mu|),
  ``multiplier_re`` / ``multiplier_im`` (point, multiplier; sorted by decreasing modulus,
  the trivial one of an autonomous orbit excluded and stored as ``trivial_multiplier``),
  ``y0`` (point, state), ``event_min`` / ``event_max`` (point, event), and with
  ``measure=True`` the extrema ``y_min``/``y_max`` (point, state) and
  ``out_min``/``out_max``/``out_mean`` (point, output) over one period;
- dimension ``special``: ``special_kind``, ``special_point`` (index into ``point``),
  ``special_value`` and ``special_detail``;
- attributes: kernel, model hash, parameter, periods, segments, autonomous, message, and the
  fixed parameter values.

Multipliers are stored as real and imaginary parts (complex arrays are not portable to
NetCDF).
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["branch_dataset", "open_branch", "plot_branch"]

_MARKERS = {"fold": ("o", "tab:red"), "PD": ("s", "tab:purple"), "BP": ("^", "tab:brown"),
            "NS": ("D", "tab:green"), "grazing": ("X", "black")}


def branch_dataset(branch: Any):
    """The xarray Dataset of a :class:`pipsym.dynamics.continuation.Branch` (module notes)."""
    import xarray as xr

    k = branch.kernel
    pts = branch.points
    npt = len(pts)
    n_mu = max(len(pt.orbit.floquet.nontrivial) for pt in pts)
    mu = np.full((npt, n_mu), np.nan + 0j)
    for i, pt in enumerate(pts):
        nt = pt.orbit.floquet.nontrivial
        mu[i, :len(nt)] = nt
    data = {
        "period": ("point", np.array([pt.orbit.period for pt in pts])),
        "stable": ("point", np.array([pt.stable for pt in pts], dtype=bool)),
        "n_unstable": ("point", np.array([pt.orbit.floquet.n_unstable for pt in pts])),
        "max_multiplier": ("point", np.array([pt.orbit.floquet.max_modulus for pt in pts])),
        "multiplier_re": (("point", "multiplier"), mu.real),
        "multiplier_im": (("point", "multiplier"), mu.imag),
        "y0": (("point", "state"), np.array([pt.orbit.y0 for pt in pts])),
        "n_switches": ("point", np.array([pt.orbit.n_events for pt in pts])),
    }
    if branch.autonomous:
        tr = np.array([pt.orbit.floquet.trivial for pt in pts], dtype=complex)
        data["trivial_multiplier"] = ("point", tr.real)
    if k.event_names:
        data["event_min"] = (("point", "event"), np.array([pt.orbit.event_min for pt in pts]))
        data["event_max"] = (("point", "event"), np.array([pt.orbit.event_max for pt in pts]))
    if all(pt.extrema for pt in pts):
        for key, dim in (("y_min", "state"), ("y_max", "state"), ("out_min", "output"),
                         ("out_max", "output"), ("out_mean", "output")):
            data[key] = (("point", dim), np.array([pt.extrema[key] for pt in pts]))
    sp = branch.special
    data["special_kind"] = ("special", np.array([s.kind for s in sp], dtype="<U8"))
    data["special_point"] = ("special", np.array([s.index for s in sp], dtype=np.int64))
    data["special_value"] = ("special", np.array([s.value for s in sp], dtype=float))
    data["special_detail"] = ("special", np.array([s.detail for s in sp], dtype="<U64"))
    coords = {
        "point": np.arange(npt),
        branch.param: ("point", np.array([pt.value for pt in pts])),
        "s": ("point", np.array([pt.s for pt in pts])),
        "label": ("point", np.array([pt.label for pt in pts], dtype="<U8")),
        "state": list(k.state_names),
        "output": list(k.output_names),
        "event": list(k.event_names),
        "multiplier": np.arange(n_mu),
    }
    p0 = pts[0].orbit.p
    attrs = {
        "kernel": k.name, "model_hash": str(getattr(k.module, "MODEL_HASH", "")),
        "param": branch.param, "periods": int(branch.periods),
        "segments": int(branch.segments), "autonomous": int(branch.autonomous),
        "message": branch.message, "tangent": pts[0].orbit.tangent,
        **{f"p_{name}": float(v) for name, v in zip(k.param_names, p0, strict=True)
           if name != branch.param},
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)


def open_branch(path: str):
    """Open a branch written by ``Branch.to_zarr`` (or ``Dataset.to_netcdf``)."""
    import xarray as xr

    p = str(path)
    if p.endswith(".nc"):
        return xr.open_dataset(p)
    return xr.open_zarr(p)


def _branch_y(ds: Any, y: str) -> np.ndarray:
    if y in ds.data_vars:
        return np.asarray(ds[y].values)
    for suffix, key in (("_max", "max"), ("_min", "min"), ("_mean", "mean")):
        if y.endswith(suffix):
            name = y[: -len(suffix)]
            if name in list(ds["output"].values):
                return np.asarray(ds[f"out_{key}"].sel(output=name).values)
            if key != "mean" and name in list(ds["state"].values):
                return np.asarray(ds[f"y_{key}"].sel(state=name).values)
    raise KeyError(f"{y!r} is neither a variable of the branch nor <output|state>_max/_min "
                   f"(outputs: {', '.join(map(str, ds['output'].values))})")


def plot_branch(ds: Any, y: str, *, ax: Any = None, color: str = "tab:blue",
                label: str | None = None, sweep: tuple[Any, Any] | None = None,
                sweep_label: str = "sweep", special: bool = True):
    """Plot a branch: stable parts solid, unstable dashed, special points marked.

    Parameters
    ----------
    ds : xarray.Dataset
        From :func:`branch_dataset` (or read back with :func:`open_branch`).
    y : str
        A data variable (e.g. "period", "max_multiplier") or ``<name>_max`` / ``_min`` /
        ``_mean`` of an output or state (e.g. "Gamma_max").
    ax : matplotlib Axes, optional
    sweep : (x, y) arrays, optional
        Brute-force sweep points to overlay (small grey dots).
    special : bool
        Mark the special points (fold o, PD s, BP ^, NS D, grazing X).

    Returns
    -------
    matplotlib.axes.Axes
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4))
    param = str(ds.attrs["param"])
    x = np.asarray(ds[param].values)
    yv = _branch_y(ds, y)
    stable = np.asarray(ds["stable"].values, dtype=bool)
    if sweep is not None:
        ax.plot(np.asarray(sweep[0]), np.asarray(sweep[1]), ".", color="0.55", ms=3,
                label=sweep_label, zorder=1)
    start = 0
    first = {True: label or "stable", False: "unstable"}
    for i in range(1, len(x) + 1):
        if i == len(x) or stable[i] != stable[start]:
            stop = min(i + 1, len(x))  # join to the next point so the curve is unbroken
            st = bool(stable[start])
            ax.plot(x[start:stop], yv[start:stop], "-" if st else "--", color=color, lw=1.5,
                    label=first.pop(st, None), zorder=2)
            start = i
    if special and ds.sizes.get("special", 0):
        seen = set()
        for kind, idx in zip(ds["special_kind"].values, ds["special_point"].values,
                             strict=True):
            mk, col = _MARKERS.get(str(kind), ("*", "k"))
            ax.plot(x[int(idx)], yv[int(idx)], mk, color=col, ms=7, mfc="none", mew=1.5,
                    label=None if kind in seen else str(kind), zorder=3)
            seen.add(kind)
    ax.set_xlabel(param)
    ax.set_ylabel(y)
    ax.legend(fontsize=8)
    return ax
