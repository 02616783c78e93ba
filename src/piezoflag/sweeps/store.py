"""The sweep store: a resumable, self-describing Zarr (v3) directory.

Layout::

    STORE.zarr/
      zarr.json            root attrs["piezoflag"]: the fingerprint (fixed
                           parameters, solver, sweep, conventions, version)
      <coordinate>/        one array per swept parameter, on its dim
      amplitude/ ...       one array per metric, shape = sweep grid (+ pair)
      x_end/               final state of each point (for continuation)
      done/                True once every array of the point is written

Crash safety. Only the driving process writes, one point at a time, in this
order: every data array, then ``compute_count``, then ``done``. A storage
chunk is exactly one chain, and the whole chunk is rewritten from memory at
each point (no read-modify-write). Zarr's local store writes a chunk to a
temporary file and renames it into place, so after a SIGKILL each chunk holds
either its previous or its new content, never a torn mix. A point is
finished if and only if its ``done`` flag is set, and the flag is written
after its data, so a kill can only lose the point in flight; a resumed sweep
recomputes exactly the points whose ``done`` is False. The store is created
in a temporary directory and renamed into place, so a kill during creation
leaves no half-made store. (Remote object stores are not supported: the
rename guarantee is a local-filesystem one.)

Compatibility. Opening an existing store compares its fingerprint with the
requested sweep: other fixed parameters, solver options, sweep axes, model
conventions, store format, or piezoflag major.minor version raise
``ValueError`` naming the first differences; ``overwrite=True`` replaces the
store (only if it is a piezoflag store).
"""

from __future__ import annotations

import json
import math
import os
import shutil
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr
import zarr

from piezoflag.integrate.solution import Status
from piezoflag.sweeps.spec import Axis, SweepSpec

__all__ = [
    "BOOL_VARS",
    "FLOAT_VARS",
    "PAIR_VARS",
    "STATUS_NAMES",
    "STORE_FORMAT",
    "SweepStore",
    "open_store",
]

#: Version of the on-disk layout; bump on any incompatible change.
STORE_FORMAT = 1
#: Scalar float metrics (LimitCycle attributes of the same name).
FLOAT_VARS = (
    "amplitude",
    "frequency",
    "omega",
    "power",
    "efficiency",
    "switch_loss",
    "power_fluid",
    "power_drag",
    "balance_residual",
    "tip_slope_max",
    "tip_angle_max",
    "t_end",
)
#: Per-pair float metrics (dim ``pair``).
PAIR_VARS = (
    "power_per_pair",
    "switch_loss_per_pair",
    "switches_per_period",
    "inversion",
)
#: Flags.
BOOL_VARS = ("saturated", "valid", "blew_up", "fluttering")
#: Status codes stored in ``status`` (index = code); -1 = not computed.
STATUS_NAMES = (*(s.name for s in Status), "ERROR")
#: Outcomes counted as failures (the sweep records them and carries on).
FAILED_STATUSES = ("T_MAX", "BLEW_UP", "SINGULAR", "ERROR")

_DESCRIPTIONS = {
    "amplitude": "peak-to-peak trailing-edge amplitude A [L]",
    "frequency": "flapping frequency f [U/L]",
    "omega": "angular frequency 2 pi f [U/L]",
    "power": "harvested power P_e, switch losses excluded [mu U^3]",
    "efficiency": "eta = P_e / (1/2 M* A)",
    "switch_loss": "mean power lost in the switches [mu U^3]",
    "power_fluid": "mean fluid -> solid power [mu U^3]",
    "power_drag": "mean drag power [mu U^3]",
    "balance_residual": "(P_fluid - P_e - switch loss) / P_fluid",
    "tip_slope_max": "max |y'(1)| over the averaged cycles",
    "tip_angle_max": "max |theta(1)| over the averaged cycles",
    "t_end": "simulated time",
    "n_cycles": "number of detected cycles",
    "power_per_pair": "harvested power per pair [mu U^3]",
    "switch_loss_per_pair": "switch loss per pair [mu U^3]",
    "switches_per_period": "switches per flapping period, per pair",
    "inversion": "inversion coefficient gamma per pair (NaN: standard load)",
    "saturated": "the limit cycle converged",
    "valid": "inside the cubic model's validity range",
    "blew_up": "the integration blew up",
    "fluttering": "self-sustained oscillation",
    "status": "outcome of the point",
    "done": "the point is computed (bookkeeping)",
    "compute_count": "times this point was computed (bookkeeping)",
    "run": "run number that computed the point (bookkeeping)",
    "compute_time": "wall time of the point [s] (bookkeeping)",
}
#: Bookkeeping variables: not results, they differ between runs.
BOOKKEEPING_VARS = ("done", "compute_count", "run", "compute_time")


def _layout(
    spec: SweepSpec, n_pairs: int, n_state: int
) -> dict[str, tuple[Any, Any, tuple[str, ...]]]:
    """name -> (dtype, fill, extra dims)."""
    out: dict[str, tuple[Any, Any, tuple[str, ...]]] = {}
    for v in FLOAT_VARS:
        out[v] = ("float64", math.nan, ())
    out["n_cycles"] = ("int32", -1, ())
    for v in PAIR_VARS:
        out[v] = ("float64", math.nan, ("pair",))
    for v in BOOL_VARS:
        out[v] = ("bool", False, ())
    out["status"] = ("int8", -1, ())
    out["done"] = ("bool", False, ())
    out["compute_count"] = ("int32", 0, ())
    out["run"] = ("int32", 0, ())
    out["compute_time"] = ("float64", math.nan, ())
    out["x_end"] = ("float64", math.nan, ("state",))
    out["n_state"] = ("int32", 0, ())
    return out


def _jsonable(x: Any) -> Any:
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_jsonable(v) for v in x]
    return x


def _diff(a: Any, b: Any, path: str = "") -> list[str]:
    if isinstance(a, dict) and isinstance(b, dict):
        out = []
        for k in sorted(set(a) | set(b), key=str):
            if k not in a or k not in b:
                out.append(
                    f"{path}{k}: {a.get(k, '<absent>')!r} (store) vs "
                    f"{b.get(k, '<absent>')!r} (requested)"
                )
            else:
                out.extend(_diff(a[k], b[k], f"{path}{k}."))
        return out
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        out = []
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            out.extend(_diff(x, y, f"{path}{i}."))
        return out
    return [] if a == b else [f"{path.rstrip('.')}: {a!r} (store) vs {b!r} (requested)"]


def _minor(v: str) -> str:
    return ".".join(str(v).split(".")[:2])


class SweepStore:
    """Results of one sweep, in memory and (optionally) in a Zarr directory.

    Parameters
    ----------
    path
        Store directory, or ``None`` for an in-memory store.
    spec
        The sweep.
    fingerprint
        JSON-ready description of everything that determines the results
        (fixed parameters, solver options, sweep, conventions, version).
    n_pairs, n_state
        Number of electrode pairs; largest state size over the sweep.
    overwrite
        Replace an existing store made with other settings.

    Raises
    ------
    ValueError
        An existing store was made with other settings or by an incompatible
        version, or ``path`` exists and is not a piezoflag store.
    """

    def __init__(
        self,
        path: str | os.PathLike[str] | None,
        *,
        spec: SweepSpec,
        fingerprint: dict[str, Any],
        n_pairs: int,
        n_state: int,
        overwrite: bool = False,
    ) -> None:
        self.spec = spec
        self.fingerprint = _jsonable(fingerprint)
        self.n_pairs = n_pairs
        self.n_state = n_state
        self.path = None if path is None else Path(path)
        self.layout = _layout(spec, n_pairs, n_state)
        self.mem = {
            name: np.full(self._full_shape(extra), fill, dtype=dt)
            for name, (dt, fill, extra) in self.layout.items()
        }
        self.group: Any = None
        self._lock: Path | None = None
        if self.path is not None:
            self._acquire_lock()
            try:
                self._open(overwrite)
            except BaseException:
                self.release()
                raise

    # -- single writer ------------------------------------------------------

    def _acquire_lock(self) -> None:
        """Refuse a second process writing the same store (``.NAME.lock`` beside it).

        A lock left by a process that no longer exists (SIGKILL, crash) is taken
        over, so an interrupted sweep resumes with no manual step.
        """
        if self.path is None:
            return
        lock = self.path.parent / f".{self.path.name}.lock"
        lock.parent.mkdir(parents=True, exist_ok=True)
        try:
            owner = int(lock.read_text().strip() or "0")
        except (FileNotFoundError, ValueError):
            owner = 0
        if owner and owner != os.getpid() and _alive(owner):
            raise ValueError(
                f"store {str(self.path)!r} is being written by another piezoflag "
                f"process (PID {owner}); wait for it to finish, or delete "
                f"{str(lock)!r} if that process is gone."
            )
        lock.write_text(str(os.getpid()))
        self._lock = lock

    def release(self) -> None:
        """Drop the writer lock (idempotent)."""
        if self._lock is None:
            return
        try:
            if self._lock.read_text().strip() == str(os.getpid()):
                self._lock.unlink()
        except FileNotFoundError:
            pass
        self._lock = None

    # -- shapes -------------------------------------------------------------

    def _extra_size(self, d: str) -> int:
        return self.n_pairs if d == "pair" else self.n_state

    def _full_shape(self, extra: tuple[str, ...]) -> tuple[int, ...]:
        return (*self.spec.shape, *(self._extra_size(d) for d in extra))

    def _chunk_region(self, index: Sequence[int]) -> tuple[slice, ...]:
        L = self.spec.chunk_shape[-1]
        b0 = (index[-1] // L) * L
        b1 = min(b0 + L, self.spec.shape[-1])
        return (*(slice(i, i + 1) for i in index[:-1]), slice(b0, b1))

    # -- opening ------------------------------------------------------------

    def _open(self, overwrite: bool) -> None:
        p = self.path
        if p is None:
            return
        if p.exists():
            stored = _read_fingerprint(p)
            if stored is None:
                raise ValueError(
                    f"store {str(p)!r} exists and is not a piezoflag sweep store; "
                    "choose another --store path (it is never deleted)."
                )
            problems = self._incompatibility(stored)
            if problems and not overwrite:
                raise ValueError(
                    f"store {str(p)!r} was made with other settings ("
                    + "; ".join(problems[:4])
                    + (f"; and {len(problems) - 4} more" if len(problems) > 4 else "")
                    + "); use --overwrite (overwrite=True) to replace it, or "
                    "another --store path."
                )
            if problems:
                shutil.rmtree(p)
            else:
                self.group = zarr.open_group(str(p), mode="r+")
                missing = [n for n in self.layout if n not in self.group.array_keys()]
                if missing:
                    raise ValueError(
                        f"store {str(p)!r} is incomplete (missing {missing}); "
                        "use --overwrite to start it again."
                    )
                for name in self.layout:
                    self.mem[name][...] = self.group[name][...]
                return
        self._create()

    def _incompatibility(self, stored: dict[str, Any]) -> list[str]:
        want = self.fingerprint
        out = []
        if stored.get("format") != want["format"]:
            out.append(
                f"store format {stored.get('format')!r}, this version writes "
                f"{want['format']!r}"
            )
        if _minor(stored.get("version", "")) != _minor(want["version"]):
            out.append(
                f"made by piezoflag {stored.get('version')!r}, this is "
                f"{want['version']!r} (results may differ between minor versions)"
            )
        for key in ("parameters", "solver", "sweep", "conventions", "n_pairs"):
            out.extend(f"{key}.{d}" for d in _diff(stored.get(key), want.get(key)))
        return out

    def _create(self) -> None:
        p = self.path
        if p is None:
            return
        p.parent.mkdir(parents=True, exist_ok=True)
        tmp = p.parent / f".{p.name}.tmp-{os.getpid()}"
        if tmp.exists():
            shutil.rmtree(tmp)
        g = zarr.open_group(str(tmp), mode="w")
        g.attrs["piezoflag"] = {**self.fingerprint, "runs": 0}
        dims = self.spec.dim_names
        by = self.spec.axis_map
        for group in self.spec.dims:
            for name in group:
                _write_coord(g, by[name], group[0])
        chunk = self.spec.chunk_shape
        for name, (dt, fill, extra) in self.layout.items():
            ex = tuple(self._extra_size(d) for d in extra)
            a = g.create_array(
                name,
                shape=self._full_shape(extra),
                chunks=(*chunk, *ex),
                dtype=dt,
                fill_value=fill,
                dimension_names=[*dims, *extra],
            )
            attrs: dict[str, Any] = {"description": _DESCRIPTIONS.get(name, name)}
            if name == "status":
                attrs["flag_values"] = list(range(len(STATUS_NAMES)))
                attrs["flag_meanings"] = " ".join(STATUS_NAMES)
            a.attrs.update(attrs)
        os.replace(tmp, p)
        self.group = zarr.open_group(str(p), mode="r+")
        self.consolidate()

    # -- runs and points ----------------------------------------------------

    def consolidate(self) -> None:
        """Consolidate the Zarr metadata, so that ``xarray.open_zarr`` opens the
        store without falling back (and warning). Called when a run ends; an
        interrupted run leaves the store readable, unconsolidated."""
        if self.group is None or self.path is None:
            return
        with warnings.catch_warnings():
            # zarr 3 marks consolidated metadata as outside its spec; xarray reads it
            warnings.simplefilter("ignore", UserWarning)
            zarr.consolidate_metadata(str(self.path))

    def begin_run(self) -> int:
        """Count a new run (resume) and return its number (1, 2, ...)."""
        if self.group is None:
            self._runs = getattr(self, "_runs", 0) + 1
            return self._runs
        meta = dict(self.group.attrs["piezoflag"])
        meta["runs"] = int(meta.get("runs", 0)) + 1
        self.group.attrs["piezoflag"] = meta
        self.consolidate()  # keep the consolidated copy of the attrs in sync
        return meta["runs"]

    @property
    def done(self) -> np.ndarray:
        """Boolean mask of finished points, shape = sweep grid."""
        return self.mem["done"]

    def write_point(
        self, index: Sequence[int], record: Mapping[str, Any], run: int
    ) -> None:
        """Store one finished point (data first, ``done`` last)."""
        idx = tuple(index)
        m = self.mem
        for v in (*FLOAT_VARS, *BOOL_VARS, "n_cycles", "compute_time"):
            m[v][idx] = record[v]
        for v in PAIR_VARS:
            m[v][idx] = np.asarray(record[v], dtype=float)
        m["status"][idx] = STATUS_NAMES.index(record["status"])
        x = record.get("x_end")
        m["x_end"][idx] = math.nan
        n = 0 if x is None else len(x)
        if n:
            m["x_end"][idx][:n] = x
        m["n_state"][idx] = n
        m["run"][idx] = run
        m["compute_count"][idx] += 1
        m["done"][idx] = True
        if self.group is None:
            return
        region = self._chunk_region(idx)
        order = [n for n in self.layout if n not in ("compute_count", "done")]
        for name in (*order, "compute_count", "done"):
            extra = self.layout[name][2]
            full = (*region, *(slice(None) for _ in extra))
            self.group[name][full] = m[name][full]
        if record["status"] == "ERROR":
            meta = dict(self.group.attrs["piezoflag"])
            errors = dict(meta.get("errors", {}))
            errors[json.dumps(list(idx))] = record.get("message", "")
            meta["errors"] = errors
            self.group.attrs["piezoflag"] = meta

    def record(self, index: Sequence[int]) -> dict[str, Any]:
        """What a finished point passes to its successor (continuation)."""
        idx = tuple(index)
        n = int(self.mem["n_state"][idx])
        return {
            "fluttering": bool(self.mem["fluttering"][idx]),
            "blew_up": bool(self.mem["blew_up"][idx]),
            "x_end": self.mem["x_end"][idx][:n].copy() if n else None,
        }

    def set_meta(self, key: str, value: Any) -> None:
        """Set an entry of the root metadata (e.g. a cached optimum)."""
        if self.group is None:
            return
        meta = dict(self.group.attrs["piezoflag"])
        meta[key] = _jsonable(value)
        self.group.attrs["piezoflag"] = meta
        self.consolidate()

    def get_meta(self, key: str, default: Any = None) -> Any:
        """Read an entry of the root metadata."""
        if self.group is None:
            return default
        return dict(self.group.attrs["piezoflag"]).get(key, default)

    # -- output -------------------------------------------------------------

    def dataset(self) -> xr.Dataset:
        """The sweep as an :class:`xarray.Dataset` (module docs of sweep)."""
        return _to_dataset(self.spec, self.mem, self.fingerprint, self.n_pairs)


def _alive(pid: int) -> bool:
    """Whether a process with this PID exists."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _write_coord(g: Any, axis: Axis, dim: str) -> None:
    vals = np.asarray(axis.values)
    if vals.dtype.kind in "US":
        dt: Any = str
    elif vals.dtype.kind == "b":
        dt = "bool"
    elif vals.dtype.kind in "iu":
        dt = "int64"
    else:
        dt = "float64"
    a = g.create_array(
        axis.name, shape=vals.shape, chunks=vals.shape, dtype=dt, dimension_names=[dim]
    )
    a[...] = vals.astype(str) if dt is str else vals


def _read_fingerprint(p: Path) -> dict[str, Any] | None:
    try:
        g = zarr.open_group(str(p), mode="r")
        meta = g.attrs.get("piezoflag")
    except Exception:  # not a zarr group at all
        return None
    return dict(meta) if isinstance(meta, Mapping) else None


def _to_dataset(
    spec: SweepSpec, mem: Mapping[str, np.ndarray], fp: Mapping[str, Any], n_pairs: int
) -> xr.Dataset:
    dims = spec.dim_names
    by = spec.axis_map
    coords: dict[str, Any] = {}
    for group in spec.dims:
        for name in group:
            coords[name] = (group[0], list(by[name].values))
    coords["pair"] = ("pair", np.arange(n_pairs))
    data: dict[str, Any] = {}
    for v in (*FLOAT_VARS, "n_cycles", *BOOL_VARS):
        data[v] = (dims, mem[v].copy())
    for v in PAIR_VARS:
        data[v] = ((*dims, "pair"), mem[v].copy())
    names = np.array([*STATUS_NAMES, "NOT_COMPUTED"], dtype=object)
    data["status"] = (dims, names[mem["status"].astype(int)].astype(str))
    for v in BOOKKEEPING_VARS:
        data[v] = (dims, mem[v].copy())
    ds = xr.Dataset(data, coords=coords)
    for v in ds.data_vars:
        ds[v].attrs["description"] = _DESCRIPTIONS.get(str(v), str(v))
    for v in BOOKKEEPING_VARS:
        ds[v].attrs["bookkeeping"] = 1
    ds.attrs.update(
        {
            "title": "piezoflag sweep",
            "piezoflag_version": str(fp.get("version")),
            "store_format": int(fp.get("format", STORE_FORMAT)),
            "parameters": json.dumps(fp.get("parameters")),
            "solver": json.dumps(fp.get("solver")),
            "sweep": json.dumps(fp.get("sweep")),
            "swept": json.dumps([a.name for a in spec.axes]),
            "conventions": json.dumps(fp.get("conventions")),
            "note": "parameters/solver hold the fixed values; swept entries are "
            "null and given by the coordinates. Bookkeeping variables differ "
            "between runs; every other variable is reproducible bit for bit.",
        }
    )
    return ds


def open_store(path: str | os.PathLike[str]) -> xr.Dataset:
    """Read a sweep store (finished or not) as an :class:`xarray.Dataset`.

    Parameters
    ----------
    path
        Store directory written by :func:`piezoflag.sweep.sweep`.

    Returns
    -------
    xarray.Dataset
        As returned by ``sweep``; points not computed yet have ``done=False``,
        NaN metrics and status ``"NOT_COMPUTED"``.

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist.
    ValueError
        If it is not a piezoflag sweep store.
    """
    p = Path(path)
    if not p.exists():
        raise FileNotFoundError(f"store {str(p)!r} does not exist.")
    fp = _read_fingerprint(p)
    if fp is None:
        raise ValueError(f"{str(p)!r} is not a piezoflag sweep store.")
    spec = spec_from_dict(fp["sweep"])
    g = zarr.open_group(str(p), mode="r")
    mem = {name: np.asarray(g[name][...]) for name in g.array_keys()}
    n_pairs = int(fp.get("n_pairs", mem["power_per_pair"].shape[-1]))
    ds = _to_dataset(spec, mem, fp, n_pairs)
    if fp.get("optimum") is not None:
        ds.attrs["optimum"] = json.dumps(fp["optimum"])
    return ds


def spec_from_dict(d: Mapping[str, Any]) -> SweepSpec:
    """Inverse of :meth:`SweepSpec.to_dict`."""
    axes = tuple(
        Axis(name=a["name"], values=tuple(a["values"]), target=tuple(a["target"]))
        for a in d["axes"]
    )
    return SweepSpec(
        axes=axes,
        dims=tuple(tuple(g) for g in d["dims"]),
        chain_length=int(d["chain_length"]),
        continuation=bool(d["continuation"]),
    )
