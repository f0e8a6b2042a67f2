"""Where sweep results go: in memory, or a Zarr directory store written point by point.

A Zarr directory store (format 2, so any Zarr reader opens it), one uncompressed chunk per sweep
point and variable; :func:`open_sweep` (or ``xarray.open_zarr``) reads it. Each finished point
is written into its chunks as soon as it arrives, and its ``done`` flag last, every chunk
atomically (a temporary file, then a rename: :mod:`pipsym.sweep.chunks`, which also says why the
chunks are written as files and not through Zarr), so a process killed at any moment loses only
the points in flight. Running the same sweep again skips the done points and continues each line
from its last done point's stored final state (``y_final``, ``clock``), which gives the same
numbers as an uninterrupted run (bitwise for fixed-step RK4). A store made by a different sweep
definition or model is refused unless ``overwrite=True``.

Nothing lost, nothing half-read:

- one writer per store (:class:`pipsym.sweep.lock.StoreLock`: a second writer is refused with
  the holder's host, pid and start time; a stale lock of a dead process is taken over);
- every point carries a checksum of its values (``checksum``, BLAKE2b of the stored bytes). On
  resume every done point is read back and checked: a chunk that a kill truncated or that was
  corrupted on disk (unreadable, or a checksum mismatch) marks its point not done again, with a
  warning naming it, and the point is recomputed;
- readers (:func:`open_sweep`) see only done points: the per-point values of a point that is
  not done (written in part when its writer died) read as NaN.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..dynamics.chaos import chaos_coords, chaos_layout
from ..plugins import get_family
from .chunks import ChunkFiles, check_raw_layout
from .lock import StoreError, StoreLock
from .plan import SweepPlan

__all__ = ["STORE_FORMAT", "MemoryStore", "ZarrStore", "layout", "only_done", "open_sweep",
           "point_checksum"]

STORE_FORMAT = 4  # bump when the store layout changes (3: message and checksum per point;
#                   4: uncompressed chunks, read and written as files)
MESSAGE_CHARS = 200
"""Characters of a point's status message kept in the store."""
_UNCHECKED = ("done", "checksum")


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
        "message": ((), (), f"U{MESSAGE_CHARS}", ""),
        "checksum": ((), (), "u8", 0),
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
    lay.update(chaos_layout(r.chaos))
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
        **chaos_coords(r.chaos),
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


def _stored(name: str, value: Any, dtype: str) -> np.ndarray:
    if dtype.startswith("U"):
        return np.asarray(str(value)[:MESSAGE_CHARS], dtype=dtype)
    return np.asarray(value, dtype=dtype)


def point_checksum(values: Mapping[str, np.ndarray]) -> int:
    """BLAKE2b (64 bits) of a point's stored values, in name order (``done`` and ``checksum``
    excluded), as they read back from the store."""
    h = hashlib.blake2b(digest_size=8)
    for name in sorted(values):
        if name in _UNCHECKED:
            continue
        v = np.ascontiguousarray(values[name])
        h.update(name.encode())
        h.update(v.tobytes() if v.dtype.kind != "U" else str(v.item()).encode("utf-8"))
    return int.from_bytes(h.digest(), "little")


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

    def values(self, res: Mapping[str, Any]) -> dict[str, np.ndarray]:
        """A point's result as the stored arrays, with its checksum."""
        vals = {name: _stored(name, res[name], dt) for name, (_, _, dt, _) in
                self.layout.items() if name not in _UNCHECKED}
        vals["checksum"] = np.asarray(point_checksum(vals), dtype="u8")
        return vals

    def write(self, index: tuple[int, ...], res: Mapping[str, Any]) -> None:
        for name, v in self.values(res).items():
            self.data[name][index] = v
        self.data["done"][index] = 1

    def close(self) -> None:
        pass

    def dataset(self):
        import xarray as xr

        plan = self.plan
        coords = {**plan.coords(), **_inner_coords(plan)}
        dims = plan.dims
        data = {name: ((*dims, *self.layout[name][0]), arr) for name, arr in self.data.items()}
        groups = np.broadcast_to(plan.groups, (*plan.shape, plan.groups.shape[-1]))
        data["groups"] = ((*dims, "param"), groups.copy())
        ds = xr.Dataset(data, coords=coords, attrs=_attrs(plan))
        return plan.family.derived(only_done(ds))


class ZarrStore(MemoryStore):
    """A Zarr (format 2) directory store, one uncompressed chunk per point and variable,
    written and read back as files (:mod:`pipsym.sweep.chunks`), with one writer (the lock)
    and checked points (module docstring)."""

    def __init__(self, plan: SweepPlan, path: Path, overwrite: bool) -> None:
        import zarr

        self.plan = plan
        self.path = Path(path)
        self.layout = layout(plan)
        self.lock = StoreLock(self.path)
        try:
            if overwrite and self.path.exists():
                shutil.rmtree(self.path)
            self.fresh = not self.path.exists()
            if self.fresh:
                self._create()
            else:
                self._check_existing()
            self.group = zarr.open_group(str(self.path), mode="r+", zarr_format=2)
            self.arrays = {name: self.group[name] for name in self.layout}
            self._check_raw()
            self.files = ChunkFiles(self.path, {name: (shape, dt) for name, (_, shape, dt, _)
                                                in self.layout.items()}, len(plan.shape))
        except BaseException:
            self.lock.release()
            raise

    def _check_existing(self) -> None:
        import zarr

        try:
            g = zarr.open_group(str(self.path), mode="r", zarr_format=2)
            attrs = dict(g.attrs)
        except Exception as err:  # noqa: BLE001 - any failure to read means "not our store"
            raise StoreError(f"store {self.path} exists but is not a readable sweep store "
                             f"({err}); pass overwrite=True to replace it") from None
        want = _attrs(self.plan)
        for key in ("store_format", "sweep_key", "model_hash"):
            if attrs.get(key) != want[key]:
                what = {"store_format": "store layout", "sweep_key": "sweep definition",
                        "model_hash": "model (kernel MODEL_HASH)"}[key]
                raise StoreError(
                    f"store {self.path} was made with a different {what} ({key} "
                    f"{attrs.get(key)!r} != {want[key]!r}); use another path or overwrite=True")

    def _check_raw(self) -> None:
        bad = [why for name, arr in self.arrays.items()
               if (why := check_raw_layout(name, arr.metadata)) is not None]
        if bad:
            raise StoreError(f"store {self.path}: per-point variables must be uncompressed "
                             f"Zarr v2 chunks ({'; '.join(bad[:3])}); use another path or "
                             "overwrite=True")

    def _create(self) -> None:
        """The empty store: coordinates and ``groups`` written by xarray, the per-point
        variables as Zarr v2 arrays without chunks (each reads as its fill value until its
        point is written; integers as 0, i.e. not done), then the consolidated metadata. It is
        built under a temporary name and renamed: it appears complete or not at all."""
        import xarray as xr
        import zarr

        plan = self.plan
        dims = plan.dims
        groups = np.broadcast_to(plan.groups, (*plan.shape, plan.groups.shape[-1])).copy()
        coords = {**plan.coords(), **_inner_coords(plan)}
        ds = xr.Dataset({"groups": ((*dims, "param"), groups)}, coords=coords,
                        attrs=_attrs(plan))
        self.path.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.path.with_name(self.path.name + ".creating")
        if tmp.exists():
            shutil.rmtree(tmp)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ds.to_zarr(str(tmp), mode="w", zarr_format=2, consolidated=False)
            g = zarr.open_group(str(tmp), mode="r+", zarr_format=2)
            for name, (idims, ishape, dt, _) in self.layout.items():
                g.create_array(
                    name, shape=(*plan.shape, *ishape), chunks=(*(1,) * len(dims), *ishape),
                    dtype=dt, fill_value=np.nan if dt.startswith("f") else None,
                    compressors=None, filters=None, order="C",
                    chunk_key_encoding={"name": "v2", "separator": "."},
                    attributes={"_ARRAY_DIMENSIONS": [*dims, *idims]})
            zarr.consolidate_metadata(str(tmp), zarr_format=2)
        os.replace(tmp, self.path)

    def _read_points(self, name: str, idx: list[tuple[int, ...]]) -> tuple[dict, set]:
        """The values of variable ``name`` at the points ``idx`` (a chunk never written: its
        fill value), and the points whose chunk cannot be read (truncated, unreadable)."""
        fill = np.full(self.layout[name][1], self.layout[name][3], dtype=self.layout[name][2])
        out, bad = {}, set()
        for i in idx:
            try:
                v = self.files.read(name, i)
            except (OSError, ValueError):  # a damaged chunk: recompute that point
                bad.add(i)
                continue
            out[i] = fill if v is None else v
        return out, bad

    def done(self) -> np.ndarray:
        """The done mask, every done point read back and checked (module docstring); damaged
        points are marked not done (in the store too) and reported in a warning."""
        done = np.zeros(self.plan.shape, dtype=bool)
        if self.fresh:
            return done
        flags, bad = self._read_points("done", [tuple(i) for i in np.ndindex(*self.plan.shape)])
        for i, v in flags.items():
            done[i] = bool(v)
        idx = [tuple(int(k) for k in i) for i in np.argwhere(done)]
        values: dict[tuple[int, ...], dict[str, np.ndarray]] = {i: {} for i in idx}
        for name in self.layout:
            if name == "done":
                continue
            got, unreadable = self._read_points(name, idx)
            bad |= unreadable
            for i, v in got.items():
                values[i][name] = v
        for i in idx:
            if i in bad:
                continue
            if int(values[i]["checksum"]) != point_checksum(values[i]):
                bad.add(i)
        if bad:
            for i in sorted(bad):
                done[i] = False
                self.files.write("done", i, 0)
            where = "; ".join(self.plan.where(i) for i in sorted(bad)[:5])
            warnings.warn(f"store {self.path}: {len(bad)} point(s) damaged (unreadable chunk or "
                          f"checksum mismatch), recomputing them: {where}"
                          + (" ..." if len(bad) > 5 else ""), RuntimeWarning, stacklevel=3)
        return done

    def carry(self, index: tuple[int, ...]) -> dict[str, Any]:
        return {"y_final": self.files.read("y_final", index).astype(float),
                "clock": self.files.read("clock", index).astype(float),
                "status": int(self.files.read("status", index))}

    def write(self, index: tuple[int, ...], res: Mapping[str, Any]) -> None:
        for name, v in self.values(res).items():
            self.files.write(name, index, v)
        self.files.write("done", index, 1)  # last: the point counts only when all is on disk

    def close(self) -> None:
        self.lock.release()

    def dataset(self):
        """The store's contents as an in-memory ``xarray.Dataset``, read as files (equal to
        :func:`open_sweep` of the store, loaded)."""
        every = [tuple(i) for i in np.ndindex(*self.plan.shape)]
        self.data = {}
        for name, (_, shape, dt, fill) in self.layout.items():
            arr = np.full((*self.plan.shape, *shape), fill, dtype=dt)
            got, _ = self._read_points(name, every)
            for i, v in got.items():
                arr[i] = v
            self.data[name] = arr
        return MemoryStore.dataset(self)


def only_done(ds: Any) -> Any:
    """``ds`` with the float per-point values of points that are not done set to NaN (a
    writer killed mid-point may have written some of them)."""
    done = ds["done"] == 1
    point_dims = set(ds["done"].dims)
    masked = {name: v.where(done) for name, v in ds.data_vars.items()
              if name not in ("done", "groups") and v.dtype.kind == "f"
              and point_dims <= set(v.dims)}
    return ds.assign(masked)


def open_sweep(path: str | Path, *, derived: bool = True, chunks: Any = None):
    """Open a sweep store as an ``xarray.Dataset`` (lazily).

    Parameters
    ----------
    path : str or Path
        The ``.zarr`` directory written by :func:`pipsym.sweep.run_sweep`. Points that are not
        done read as NaN (:func:`only_done`), so a store being written can be read at any time.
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
        ds = only_done(xr.open_zarr(str(path), consolidated=True, chunks=chunks))
    return get_family(ds.attrs.get("family")).derived(ds) if derived else ds
