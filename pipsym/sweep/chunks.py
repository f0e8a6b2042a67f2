"""The per-point chunk files of a sweep store, read and written as files.

A sweep store's per-point variables are Zarr format 2 arrays with one chunk per point and
variable, stored **uncompressed** (no compressor, no filters, C order, ``.`` as the key
separator): the chunk of point ``(i, j, k)`` of a variable with two inner dimensions is the
file ``<variable>/i.j.k.0.0`` holding the C-order bytes of the point's value, and nothing
else (the Zarr v2 specification's chunk storage). Every Zarr reader (``xarray.open_zarr``,
:func:`pipsym.sweep.open_sweep`) reads them as usual.

Why the writer does not go through Zarr. A point has 15-30 small chunks (a few hundred bytes
to a few kB each). Through zarr-python each chunk write is a round trip to its I/O thread of
about 1 ms, 14 ms per point: 5.5 s of the 40 s of Fig. 8's 400-point sweep on one worker.
Written here, a chunk is one file write and one atomic rename (``os.replace``: a kill leaves
the old chunk or the new one, never half of one), about 25 us. Reading a 400-point variable
back costs 4 ms here against 60-160 ms through Zarr, which is what checking a store on resume
and returning the finished sweep's dataset do.

A chunk file whose size is not its value's is *damaged* (:class:`DamagedChunk`): the store
recomputes that point (:meth:`pipsym.sweep.store.ZarrStore.done`). A missing file is a point
not written (its fill value).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["ChunkFiles", "DamagedChunk", "check_raw_layout"]


class DamagedChunk(OSError):
    """A chunk file that is not a whole value (truncated by a kill, or replaced)."""


def check_raw_layout(name: str, metadata: Any) -> str | None:
    """Why the Zarr v2 array ``name`` with ``metadata`` cannot be read and written as raw chunk
    files (None if it can)."""
    d = metadata.to_dict()
    bad = {k: d.get(k) for k in ("compressor", "filters") if d.get(k) is not None}
    if d.get("order", "C") != "C":
        bad["order"] = d["order"]
    if d.get("dimension_separator", ".") != ".":
        bad["dimension_separator"] = d["dimension_separator"]
    if not bad:
        return None
    return f"{name}: " + ", ".join(f"{k} = {v!r}" for k, v in bad.items())


class ChunkFiles:
    """The chunk files of a store's per-point variables.

    Parameters
    ----------
    root : Path
        The store directory.
    variables : mapping
        Variable -> (inner shape, NumPy dtype string) of its per-point value.
    n_lead : int
        Number of point dimensions (the chunk index of a point is its index, then zeros for
        the inner dimensions, each stored whole).
    """

    def __init__(self, root: Path, variables: dict[str, tuple[tuple[int, ...], str]],
                 n_lead: int) -> None:
        self.root = Path(root)
        self._root = str(self.root)
        self._pid = os.getpid()
        self.n_lead = n_lead
        self.spec = {name: (tuple(shape), np.dtype(dt)) for name, (shape, dt) in
                     variables.items()}

    def path(self, name: str, index: tuple[int, ...]) -> str:
        """The chunk file of variable ``name`` at the point ``index``."""
        inner = len(self.spec[name][0])
        key = ".".join([str(int(i)) for i in index] + ["0"] * inner)
        return os.path.join(self._root, name, key)

    def write(self, name: str, index: tuple[int, ...], value: Any) -> None:
        """Write a point's value of ``name`` atomically (a temporary file, then a rename)."""
        shape, dtype = self.spec[name]
        data = np.asarray(value, dtype=dtype)
        if data.shape != shape:
            data = data.reshape(shape)
        final = self.path(name, index)
        head, tail = os.path.split(final)
        tmp = os.path.join(head, f".{tail}.{self._pid}.tmp")
        with open(tmp, "wb") as f:
            f.write(data.tobytes())  # C order, whatever the array's layout
        os.replace(tmp, final)

    def read(self, name: str, index: tuple[int, ...]) -> np.ndarray | None:
        """A point's value of ``name``; None when its chunk was never written.

        Raises
        ------
        DamagedChunk
            The file does not hold exactly one value of the variable's shape and dtype.
        """
        shape, dtype = self.spec[name]
        path = self.path(name, index)
        try:
            with open(path, "rb") as f:
                raw = f.read()
        except FileNotFoundError:
            return None
        want = dtype.itemsize * int(np.prod(shape, dtype=np.int64))
        if len(raw) != want:
            raise DamagedChunk(f"{path}: {len(raw)} bytes, a value of {name} has {want}")
        return np.frombuffer(raw, dtype=dtype).reshape(shape).copy()
