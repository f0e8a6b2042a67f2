"""Where sweep results go: in memory, or a Zarr directory store written point by point.

A Zarr directory store (format 2, so any Zarr reader opens it), one chunk per sweep point and
variable; :func:`open_sweep` (or ``xarray.open_zarr``) reads it. Each finished point is written
into its region as soon as it arrives, and the ``done`` mask last, every chunk atomically (Zarr
writes a temporary file and renames it), so a process killed at any moment loses only the
points in flight. Running the same sweep again skips the done points and continues each line
from its last done point's stored final state (``y_final``, ``clock``), which gives the same
numbers as an uninterrupted run (bitwise for fixed-step RK4). A store made by a different sweep
definition or model is refused unless ``overwrite=True``.
"""

from __future__ import annotations

import json
import os
import shutil
import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..plugins import get_family
from ..validation import ParameterError
from .plan import SweepPlan

__all__ = ["STORE_FORMAT", "MemoryStore", "ZarrStore", "layout", "open_sweep"]

STORE_FORMAT = 2  # bump when the store layout changes (2: model-neutral layout, family attr)


def layout(plan: SweepPlan) -> dict[str, tuple[tuple[str, ...], tuple[int, ...], str, Any]]:
    """Variable -> (inner dims, inner shape, dtype, fill value) of the per-point variables: the
    generic ones and the family's (:meth:`pipsym.plugins.Family.reduction_layout`)."""
    k = plan.kernel
    n, n_out, n_ang = k.n_states, len(k.output_names), len(k.angle_outputs)
    r = plan.sweep.run
    ns = len(plan.sweep.spectra)
    lay = {
        "done": ((), (), "u1", 0),
        "status": ((), (), "i1", 0),
        "elapsed": ((), (), "f8", np.nan),
        "clock": (("clock_field",), (3,), "f8", np.nan),
        "y_stats": (("stat", "state"), (3, n), "f8", np.nan),
        "y_final": (("state",), (n,), "f8", np.nan),
    }
    if n_out:
        lay["out_stats"] = (("stat", "output"), (3, n_out), "f8", np.nan)
    if n_ang:
        lay["angle_rate"] = (("angle",), (n_ang,), "f8", np.nan)
    lay.update(plan.family.reduction_layout(k))
    if r.max_poincare > 0:
        lay["poincare"] = (("sample", "state"), (r.max_poincare, n), "f8", np.nan)
    if ns:
        lay["spectrum"] = (("var", "omega"), (ns, r.n_omega), "f4", np.nan)
        lay["peaks"] = (("var", "rank", "peak"), (ns, r.n_peaks, 2), "f8", np.nan)
    return lay


def _inner_coords(plan: SweepPlan) -> dict[str, Any]:
    k = plan.kernel
    r = plan.sweep.run
    c: dict[str, Any] = {
        "clock_field": np.array(["t_start", "t_final", "n_steps"]),
        "stat": np.array(["min", "max", "mean"]),
        "state": np.array(k.state_names),
        "param": np.array(k.param_names),
    }
    if k.output_names:
        c["output"] = np.array(k.output_names)
    if k.angle_outputs:
        c["angle"] = np.array([k.output_names[i] for i in k.angle_outputs])
    if r.max_poincare > 0:
        c["sample"] = np.arange(r.max_poincare)
    if plan.sweep.spectra:
        c["var"] = np.array(plan.sweep.spectra)
        c["omega"] = np.linspace(0.0, r.omega_max, r.n_omega)
        c["rank"] = np.arange(1, r.n_peaks + 1)
        c["peak"] = np.array(["omega", "amplitude"])
    return c


def _attrs(plan: SweepPlan) -> dict[str, Any]:
    s = plan.sweep
    k = plan.kernel
    return {
        "title": f"pipsym sweep {s.name!r}",
        "sweep": json.dumps(s.to_dict(), sort_keys=True),
        "sweep_key": s.key(),
        "store_format": STORE_FORMAT,
        "variant": s.variant,
        "family": plan.family.name,
        "model_hash": str(k.module.MODEL_HASH),
        "generator_hash": str(k.module.GENERATOR_HASH),
        **plan.family.store_notes(k),
    }


class MemoryStore:
    """Results held in memory (``store=None``)."""

    def __init__(self, plan: SweepPlan) -> None:
        self.plan = plan
        self.layout = layout(plan)
        self.data = {name: np.full((*plan.shape, *shape), fill, dtype=dt)
                     for name, (_, shape, dt, fill) in self.layout.items()}

    def done(self) -> np.ndarray:
        return self.data["done"].astype(bool)

    def carry(self, index: tuple[int, ...]) -> dict[str, Any]:
        return {"y_final": self.data["y_final"][index].copy(),
                "clock": self.data["clock"][index].copy(),
                "status": int(self.data["status"][index])}

    def write(self, index: tuple[int, ...], res: Mapping[str, Any]) -> None:
        for name in self.layout:
            if name != "done":
                self.data[name][index] = res[name]
        self.data["done"][index] = 1

    def flush(self) -> None:
        pass

    def dataset(self):
        import xarray as xr

        plan = self.plan
        coords = {**plan.coords(), **_inner_coords(plan)}
        dims = plan.dims
        data = {name: ((*dims, *self.layout[name][0]), arr) for name, arr in self.data.items()}
        groups = np.broadcast_to(plan.groups, (*plan.shape, plan.groups.shape[-1]))
        data["groups"] = ((*dims, "param"), groups.copy())
        return plan.family.derived(xr.Dataset(data, coords=coords, attrs=_attrs(plan)))


class ZarrStore:
    """A Zarr (format 2) directory store, one chunk per point and variable."""

    def __init__(self, plan: SweepPlan, path: Path, overwrite: bool) -> None:
        import zarr

        self.plan = plan
        self.path = Path(path)
        self.layout = layout(plan)
        if overwrite and self.path.exists():
            shutil.rmtree(self.path)
        if self.path.exists():
            self._check_existing()
        else:
            self._create()
        self.group = zarr.open_group(str(self.path), mode="r+", zarr_format=2)
        self.arrays = {name: self.group[name] for name in self.layout}

    def _check_existing(self) -> None:
        import zarr

        try:
            g = zarr.open_group(str(self.path), mode="r", zarr_format=2)
            attrs = dict(g.attrs)
        except Exception as err:  # noqa: BLE001 - any failure to read means "not our store"
            raise ParameterError(f"store {self.path} exists but is not a readable sweep store "
                                 f"({err}); pass overwrite=True to replace it") from None
        want = _attrs(self.plan)
        for key in ("store_format", "sweep_key", "model_hash"):
            if attrs.get(key) != want[key]:
                what = {"store_format": "store layout", "sweep_key": "sweep definition",
                        "model_hash": "model (kernel MODEL_HASH)"}[key]
                raise ParameterError(
                    f"store {self.path} was made with a different {what} ({key} "
                    f"{attrs.get(key)!r} != {want[key]!r}); use another path or overwrite=True")

    def _create(self) -> None:
        import dask.array as da
        import xarray as xr

        plan = self.plan
        dims = plan.dims
        lead_chunks = (1,) * len(plan.shape)
        data = {}
        encoding = {}
        for name, (idims, ishape, dt, fill) in self.layout.items():
            arr = da.full((*plan.shape, *ishape), fill, dtype=dt, chunks=(*lead_chunks, *ishape))
            data[name] = ((*dims, *idims), arr)
            encoding[name] = {"chunks": (*lead_chunks, *ishape)}
            if dt.startswith("f"):
                encoding[name]["_FillValue"] = np.nan
            else:
                encoding[name]["_FillValue"] = None  # missing chunks read as 0 (not done)
        groups = np.broadcast_to(plan.groups, (*plan.shape, plan.groups.shape[-1])).copy()
        data["groups"] = ((*dims, "param"), groups)
        coords = {**plan.coords(), **_inner_coords(plan)}
        ds = xr.Dataset(data, coords=coords, attrs=_attrs(plan))
        self.path.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.path.with_name(self.path.name + ".creating")
        if tmp.exists():
            shutil.rmtree(tmp)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ds.to_zarr(str(tmp), mode="w", compute=False, zarr_format=2, consolidated=True,
                       encoding=encoding)
        os.replace(tmp, self.path)  # the store appears complete or not at all

    def done(self) -> np.ndarray:
        return np.asarray(self.arrays["done"][...]).astype(bool)

    def carry(self, index: tuple[int, ...]) -> dict[str, Any]:
        return {"y_final": np.asarray(self.arrays["y_final"][index], dtype=float),
                "clock": np.asarray(self.arrays["clock"][index], dtype=float),
                "status": int(self.arrays["status"][index])}

    def write(self, index: tuple[int, ...], res: Mapping[str, Any]) -> None:
        for name, arr in self.arrays.items():
            if name != "done":
                arr[index] = res[name]
        self.arrays["done"][index] = 1  # last: the point counts only when all of it is on disk

    def flush(self) -> None:
        pass

    def dataset(self):
        return open_sweep(self.path)


def open_sweep(path: str | Path, *, derived: bool = True, chunks: Any = None):
    """Open a sweep store as an ``xarray.Dataset`` (lazily).

    Parameters
    ----------
    path : str or Path
        The ``.zarr`` directory written by :func:`run_sweep`.
    derived : bool
        Add the named derived variables of the kernel's family (``Family.derived``; the PIP:
        :func:`pipsym.pip.add_derived`).
    chunks : optional
        Passed to ``xarray.open_zarr``: None (default) reads through Zarr without dask (fast
        for the many small per-point chunks), ``{}`` or ``"auto"`` gives dask arrays.
    """
    import xarray as xr

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = xr.open_zarr(str(path), consolidated=True, chunks=chunks)
    return get_family(ds.attrs.get("family")).derived(ds) if derived else ds
