"""Simulation results: time, states, multipliers and named output channels with units.

A `Results` object holds one run in memory. A `ResultsWriter` streams a run to an HDF5
file while it goes (DESIGN.md, decision 7), so a killed run keeps every row that was
flushed, and ``Results.load`` reads that file back, complete or not.

HDF5 layout (``version = 1``)
-----------------------------
Root attributes

``format``
    ``"fmbs-results"``. ``Results.load`` refuses files without it.
``version``
    ``1``, the layout described here.
``info``
    JSON string: model name, formulation, solver stats, ``status``, ``message``, removed
    (redundant) constraint equations, non-unique reactions, ... The writer stores
    ``status = "running"`` when it opens the file, unless the caller gave a status.
``complete``
    bool. False while the writer is open, and after a crash; True once
    ``ResultsWriter.close()`` has written the final ``info``. ``Results.load`` copies it to
    ``info["complete"]``.

Datasets, float64, row ``i`` belongs to time ``t[i]``

``t``
    ``(N,)``, attribute ``unit = "s"``. Non-decreasing (an event may repeat a time).
``q``, ``v``, ``lam``
    ``(N, nq)``, ``(N, nv)``, ``(N, nlam)``; ``lam`` may have 0 columns. Attribute
    ``names``: JSON list of the coordinate names.
``channels/<name>``
    ``(N,)`` for a scalar channel, ``(N, k)`` for ``k`` components. Attributes ``name``
    (the channel name exactly as given), ``unit``, ``components`` (JSON list) and
    ``description``. A ``/`` in a name makes nested groups, so the channel
    ``"joint/crank_pin/force"`` is the dataset ``channels/joint/crank_pin/force``; the
    ``channels`` group has the attribute ``names``, the JSON list of channel names in order.

Files written by `ResultsWriter` are chunked and resizable along axis 0, without
compression (gzip costs more than the write itself at these sizes); the ``t`` dataset has
fill value NaN. They use the HDF5 single-writer/multiple-reader (SWMR) mode, so another
process can read the file while the run goes, and a file whose writer was killed stays
readable: ``Results.load`` opens it in SWMR read mode when a plain open is refused, and
keeps the rows that every dataset holds (the shortest length, without trailing NaN times).

Flushing
--------
The writer keeps up to ``flush_every`` rows in memory and writes them to the file, followed
by an HDF5 flush, when the buffer is full, when ``flush_seconds`` have passed since the last
flush (checked on each append, there is no background thread), on ``flush()`` and on
``close()``. Rows still in the buffer when the process dies are lost. The file does not
depend on how the rows were grouped into ``append``/``append_block`` calls or flushes.
"""

from __future__ import annotations

import difflib
import json
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

FORMAT = "fmbs-results"
FORMAT_VERSION = 1
# Target size of one HDF5 chunk. Small enough that a flush of a few hundred rows rewrites
# little, large enough that long runs do not create millions of chunks.
CHUNK_BYTES = 16 * 1024
MIN_CHUNK_ROWS = 64
# Libver bounds for streamed files: SWMR needs the 1.10 file format at least.
SWMR_LIBVER = ("v110", "latest")
# Number of suggestions in the KeyError for an unknown channel.
N_CLOSE_MATCHES = 5
STATES = ("q", "v", "lam")
# Internal key prefix of a channel (its HDF5 path), so a channel named "q" is not `q`.
CHANNEL_PREFIX = "channels/"


@dataclass(frozen=True)
class ChannelSpec:
    """Name, unit and components of one output channel.

    Parameters
    ----------
    name : str
        Slash-separated path, e.g. ``"joint/crank_pin/force"`` or ``"body/bar1/position"``.
    unit : str
        SI unit, e.g. ``"N"``, ``"N m"``, ``"m"``, ``"rad"``, ``"m/s"``; ``""`` if none.
    components : tuple of str
        Component labels, e.g. ``("x", "y", "z")``; ``()`` for a scalar channel.
    description : str
        Free text, e.g. the frame in which a force is resolved.
    """

    name: str
    unit: str
    components: tuple[str, ...]
    description: str = ""

    def __post_init__(self):
        if not isinstance(self.name, str):
            raise TypeError(f"ChannelSpec `name` must be a str, got {type(self.name).__name__}.")
        parts = self.name.split("/")
        if any(p in ("", ".", "..") for p in parts):
            raise ValueError(
                f"Channel name {self.name!r} is invalid: it must be '/'-separated parts that "
                "are neither empty nor '.' or '..' (e.g. 'joint/crank_pin/force')."
            )
        if not isinstance(self.unit, str):
            raise TypeError(f"Channel {self.name!r}: `unit` must be a str, e.g. 'N' or ''.")
        if isinstance(self.components, str):
            raise TypeError(
                f"Channel {self.name!r}: `components` must be a tuple of str such as "
                f"('x', 'y', 'z'), not the string {self.components!r}."
            )
        components = tuple(self.components)
        if not all(isinstance(c, str) for c in components):
            raise TypeError(f"Channel {self.name!r}: every component must be a str.")
        if len(set(components)) != len(components):
            raise ValueError(f"Channel {self.name!r}: components {components} repeat a label.")
        object.__setattr__(self, "components", components)
        if not isinstance(self.description, str):
            raise TypeError(f"Channel {self.name!r}: `description` must be a str.")

    @property
    def row_shape(self) -> tuple[int, ...]:
        """Shape of one time sample: ``()`` for a scalar channel, else ``(k,)``."""
        return (len(self.components),) if self.components else ()


class Results:
    """Time, states, multipliers and named output channels with units.

    Parameters
    ----------
    t : array_like, shape (N,)
        Times, finite and non-decreasing.
    q, v, lam : array_like, shape (N, nq), (N, nv), (N, nlam)
        Position coordinates, velocity coordinates, Lagrange multipliers.
    channels : dict
        ``name -> (ChannelSpec, values)`` with values of shape ``(N,)`` (scalar channel)
        or ``(N, k)`` (``k`` components).
    info : dict
        JSON-serialisable run information (model name, formulation, solver stats,
        status, message, ...).
    coordinate_names : dict
        Keys ``"q"``, ``"v"``, ``"lam"``, each a list of names, one per column.

    Use `from_arrays` to get default coordinate names; `load` reads a saved or streamed file.
    """

    def __init__(self, t, q, v, lam, channels, info, coordinate_names):
        self.t = _as_float_array(t, "`t`")
        if self.t.ndim != 1:
            raise ValueError(f"`t` must be 1-dimensional, got shape {self.t.shape}.")
        if not np.all(np.isfinite(self.t)):
            raise ValueError("`t` must be finite (it holds NaN or inf).")
        if np.any(np.diff(self.t) < 0.0):
            i = int(np.flatnonzero(np.diff(self.t) < 0.0)[0])
            raise ValueError(
                f"`t` must be non-decreasing, but t[{i + 1}] = {float(self.t[i + 1])!r} < "
                f"t[{i}] = {float(self.t[i])!r}."
            )
        n = self.t.shape[0]
        states = {}
        for key, arr in zip(STATES, (q, v, lam)):
            a = _as_float_array(arr, f"`{key}`")
            if a.ndim != 2 or a.shape[0] != n:
                raise ValueError(
                    f"`{key}` must have shape (N, n{key}) with N = len(t) = {n}, "
                    f"got shape {a.shape}."
                )
            states[key] = a
        self.q, self.v, self.lam = states["q"], states["v"], states["lam"]
        self.coordinate_names = _check_coordinate_names(
            coordinate_names, {k: a.shape[1] for k, a in states.items()}
        )
        if not isinstance(channels, Mapping):
            raise TypeError("`channels` must be a dict name -> (ChannelSpec, values).")
        self.channels: dict[str, tuple[ChannelSpec, np.ndarray]] = {}
        for name, entry in channels.items():
            try:
                spec, values = entry
            except (TypeError, ValueError):
                raise TypeError(
                    f"Channel {name!r}: expected a (ChannelSpec, values) pair."
                ) from None
            if not isinstance(spec, ChannelSpec):
                raise TypeError(f"Channel {name!r}: the first item must be a ChannelSpec.")
            if spec.name != name:
                raise ValueError(f"Channel key {name!r} differs from its spec name {spec.name!r}.")
            values = _as_float_array(values, f"channel {name!r}")
            if values.shape != (n, *spec.row_shape):
                raise ValueError(
                    f"Channel {name!r} must have shape {(n, *spec.row_shape)} (N = len(t), "
                    f"components {spec.components}), got shape {values.shape}."
                )
            self.channels[name] = (spec, values)
        _check_channel_tree(list(self.channels))
        if not isinstance(info, Mapping):
            raise TypeError("`info` must be a dict.")
        self.info = dict(info)

    @classmethod
    def from_arrays(cls, t, q, v, lam, channels, info, coordinate_names=None) -> Results:
        """Build `Results` from arrays, checking every shape.

        ``lam=None`` means no multipliers (0 columns). ``coordinate_names=None`` names the
        columns ``q0, q1, ...``, ``v0, ...``, ``lam0, ...``; a dict may give only some keys.
        Raises ValueError naming the offending array or channel.
        """
        t_arr = np.asarray(t)
        if lam is None:
            lam = np.empty((t_arr.shape[0] if t_arr.ndim else 0, 0))
        names = dict(coordinate_names or {})
        for key, arr in zip(STATES, (q, v, lam)):
            if key not in names:
                a = np.asarray(arr)
                width = a.shape[1] if a.ndim == 2 else 0
                names[key] = [f"{key}{i}" for i in range(width)]
        return cls(t, q, v, lam, channels, info, names)

    def __len__(self) -> int:
        return self.t.shape[0]

    def names(self) -> list[str]:
        """Channel names in the order they were defined."""
        return list(self.channels)

    def _entry(self, name) -> tuple[ChannelSpec, np.ndarray]:
        try:
            return self.channels[name]
        except KeyError:
            close = difflib.get_close_matches(str(name), self.names(), n=N_CLOSE_MATCHES)
            if close:
                hint = "close matches: " + ", ".join(repr(c) for c in close)
            else:
                hint = f"no close match among the {len(self.channels)} channels " + (
                    "(see Results.names())" if self.channels else "(there are none)"
                )
            raise KeyError(f"Unknown channel {name!r}; {hint}.") from None

    def channel(self, name) -> np.ndarray:
        """Values of channel `name`, shape (N,) or (N, k)."""
        return self._entry(name)[1]

    def unit(self, name) -> str:
        """Unit of channel `name`."""
        return self._entry(name)[0].unit

    def at(self, t) -> dict[str, float | np.ndarray]:
        """Every channel linearly interpolated at time `t`.

        Returns ``name -> float`` for scalar channels and ``name -> ndarray (k,)`` otherwise.
        Where an event repeats a time, the value after the repeated time is returned.
        Raises ValueError if `t` lies outside ``[t[0], t[-1]]``.
        """
        t = float(t)
        n = len(self)
        if n == 0:
            raise ValueError("Results hold no rows; there is nothing to interpolate.")
        if not (self.t[0] <= t <= self.t[-1]):
            raise ValueError(
                f"t = {t!r} lies outside the results' time range "
                f"[{float(self.t[0])!r}, {float(self.t[-1])!r}]."
            )
        if t == self.t[-1]:
            i, w = n - 1, 0.0
        else:
            # t[i] <= t < t[i + 1]: the last sample at or before t.
            i = int(np.searchsorted(self.t, t, side="right")) - 1
            w = (t - self.t[i]) / (self.t[i + 1] - self.t[i])
        out: dict[str, float | np.ndarray] = {}
        for name, (spec, y) in self.channels.items():
            value = y[i] if w == 0.0 else y[i] + w * (y[i + 1] - y[i])
            out[name] = float(value) if not spec.components else np.array(value)
        return out

    def save(self, path) -> Path:
        """Write the results to an HDF5 file (layout in the module docstring)."""
        path = Path(path)
        info = dict(self.info)
        complete = bool(info.pop("complete", True))
        info_json = _info_json(info)
        specs = [spec for spec, _ in self.channels.values()]
        with h5py.File(path, "w") as f:
            _write_header(f, info_json, complete)
            arrays = {"t": self.t, "q": self.q, "v": self.v, "lam": self.lam}
            arrays.update({_ch(name): y for name, (_, y) in self.channels.items()})
            _create_datasets(f, self.coordinate_names, specs, data=arrays)
        return path

    @classmethod
    def load(cls, path) -> Results:
        """Read a file written by `save` or `ResultsWriter`, complete or not.

        ``info["complete"]`` is False for a file whose writer is still open or was killed;
        the result then holds every row that was flushed. Raises ValueError naming the
        file if it is not an fmbs results file.
        """
        path = Path(path)
        if not path.is_file():
            raise FileNotFoundError(f"No results file at {str(path)!r}.")
        with _open_for_reading(path) as f:
            fmt = _attr_str(f.attrs.get("format"))
            if fmt != FORMAT:
                raise ValueError(
                    f"{str(path)!r} is an HDF5 file but not an fmbs results file "
                    f"(root attribute 'format' is {fmt!r}, expected {FORMAT!r})."
                )
            version = f.attrs.get("version")
            if version != FORMAT_VERSION:
                raise ValueError(
                    f"{str(path)!r} has fmbs results version {version!r}; this fmbs reads "
                    f"version {FORMAT_VERSION}."
                )
            try:
                info = json.loads(_attr_str(f.attrs["info"]))
                complete = bool(f.attrs["complete"])
                ch_names = json.loads(_attr_str(f["channels"].attrs["names"]))
                datasets = {key: f[key] for key in ("t", *STATES)}
                coordinate_names = {
                    key: json.loads(_attr_str(datasets[key].attrs["names"])) for key in STATES
                }
                datasets.update({_ch(name): f["channels"][name] for name in ch_names})
            except (KeyError, ValueError) as exc:
                raise ValueError(f"{str(path)!r} is a malformed fmbs results file: {exc}") from exc
            lengths = {key: ds.shape[0] for key, ds in datasets.items()}
            n = min(lengths.values())
            if complete and len(set(lengths.values())) != 1:
                raise ValueError(
                    f"{str(path)!r} is marked complete but its datasets differ in length: "
                    f"{lengths}."
                )
            t = datasets["t"][:n]
            if not complete:
                # Rows beyond the last full flush of a killed writer hold the NaN fill value.
                finite = np.isfinite(t)
                n = 0 if not finite.any() else int(np.flatnonzero(finite)[-1]) + 1
                t = t[:n]
            arrays = {key: ds[:n] for key, ds in datasets.items() if key != "t"}
            channels = {}
            for name in ch_names:
                attrs = datasets[_ch(name)].attrs
                spec = ChannelSpec(
                    name=_attr_str(attrs["name"]),
                    unit=_attr_str(attrs["unit"]),
                    components=tuple(json.loads(_attr_str(attrs["components"]))),
                    description=_attr_str(attrs["description"]),
                )
                channels[spec.name] = (spec, arrays[_ch(name)])
        info["complete"] = complete
        return cls(t, arrays["q"], arrays["v"], arrays["lam"], channels, info, coordinate_names)

    def plot(self, names, path=None, *, ax=None):
        """Plot channels against time, one subplot per channel, components as lines.

        Parameters
        ----------
        names : str or sequence of str
            Channel names.
        path : path-like, optional
            If given, the figure is saved there as PNG. Without `ax`, the figure is then
            made outside pyplot, so batch runs do not pile up open figures.
        ax : Axes or sequence of Axes, optional
            One Axes per channel to draw into.

        Returns
        -------
        matplotlib.figure.Figure
        """
        names = [names] if isinstance(names, str) else list(names)
        if not names:
            raise ValueError("`names` must list at least one channel.")
        entries = [self._entry(name) for name in names]
        if ax is None:
            size = (6.4, 1.0 + 2.2 * len(names))
            if path is None:
                import matplotlib.pyplot as plt

                fig, axes = plt.subplots(len(names), 1, sharex=True, squeeze=False, figsize=size)
            else:
                from matplotlib.figure import Figure

                fig = Figure(figsize=size)
                axes = fig.subplots(len(names), 1, sharex=True, squeeze=False)
            axes = list(axes[:, 0])
        else:
            axes = [ax] if not isinstance(ax, Sequence | np.ndarray) else list(np.ravel(ax))
            if len(axes) != len(names):
                raise ValueError(f"`ax` holds {len(axes)} Axes for {len(names)} channels.")
            fig = axes[0].figure
        for a, (spec, y) in zip(axes, entries):
            if spec.components:
                for j, label in enumerate(spec.components):
                    a.plot(self.t, y[:, j], label=label)
                a.legend(loc="best", fontsize="small")
            else:
                a.plot(self.t, y)
            a.set_ylabel(f"{spec.name} [{spec.unit or '-'}]", fontsize="small")
            a.set_title(spec.name, fontsize="small", loc="left")
            a.grid(True, alpha=0.3)
        axes[-1].set_xlabel("t [s]")
        if path is not None:
            fig.tight_layout()
            fig.savefig(Path(path), format="png")
        return fig

    def __repr__(self) -> str:
        n = len(self)
        span = f"t = [{self.t[0]:g}, {self.t[-1]:g}] s" if n else "no time range"
        status = self.info.get("status", "unknown")
        extra = "" if self.info.get("complete", True) else ", incomplete"
        return (
            f"<Results: {n} points, {span}, {len(self.channels)} channels, "
            f"status {status!r}{extra}>"
        )


class ResultsWriter:
    """Stream a run to HDF5, row by row as the integrator accepts steps.

    Rows are buffered and flushed at least every `flush_every` rows and, checked on each
    append, every `flush_seconds`; a run killed mid-way leaves a file that `Results.load`
    reads with every flushed row and ``info["complete"] is False``. Use it as a context
    manager: an exception inside the block closes the file with status ``"failed"`` and the
    exception text as message.

    Parameters
    ----------
    path : path-like
        File to create (an existing file is overwritten).
    nq, nv, nlam : int
        Widths of ``q``, ``v`` and ``lam`` (``nlam`` may be 0).
    coordinate_names : dict
        Keys ``"q"``, ``"v"``, ``"lam"``, each a list of ``nq``, ``nv``, ``nlam`` names.
    channel_specs : list of ChannelSpec
        The output channels; every append gives a value for each.
    info : dict
        JSON-serialisable run information written at once; ``status`` defaults to
        ``"running"``.
    flush_every : int
        Maximum number of rows held in memory.
    flush_seconds : float
        Maximum time between flushes while rows arrive.
    """

    def __init__(
        self,
        path,
        *,
        nq,
        nv,
        nlam,
        coordinate_names,
        channel_specs,
        info,
        flush_every=200,
        flush_seconds=2.0,
    ):
        self.path = Path(path)
        widths = {}
        for key, w in zip(STATES, (nq, nv, nlam)):
            if isinstance(w, bool) or not isinstance(w, int | np.integer) or w < 0:
                raise ValueError(f"`n{key}` must be a non-negative int, got {w!r}.")
            widths[key] = int(w)
        self._coordinate_names = _check_coordinate_names(coordinate_names, widths)
        specs = list(channel_specs)
        for spec in specs:
            if not isinstance(spec, ChannelSpec):
                raise TypeError(f"`channel_specs` must hold ChannelSpec objects, got {spec!r}.")
        _check_channel_tree([s.name for s in specs])
        if isinstance(flush_every, bool) or not isinstance(flush_every, int) or flush_every < 1:
            raise ValueError(f"`flush_every` must be a positive int, got {flush_every!r}.")
        if not (flush_seconds > 0.0):
            raise ValueError(f"`flush_seconds` must be positive, got {flush_seconds!r}.")
        if not isinstance(info, Mapping):
            raise TypeError("`info` must be a dict.")
        self._info = {"status": "running", **info}
        info_json = _info_json(self._info)

        self.flush_every = flush_every
        self.flush_seconds = float(flush_seconds)
        self._specs = specs
        self._row_shapes = {"t": (), **{k: (w,) for k, w in widths.items()}}
        self._row_shapes.update({_ch(s.name): s.row_shape for s in specs})
        # One packed row buffer, columns t, q, v, lam, then the channels: a row is checked
        # for NaN/inf in one call (per-array checks cost ~5 us each on a 70-DoF model).
        self._columns = {}
        col = 0
        for key, shape in self._row_shapes.items():
            width = shape[0] if shape else 1
            self._columns[key] = slice(col, col + width)
            col += width
        self._buffer = np.empty((flush_every, col))
        self._n_buffered = 0
        self._n_flushed = 0
        self._t_last = -math.inf
        self._closed = False

        self._file = h5py.File(self.path, "w", libver=SWMR_LIBVER)
        try:
            _write_header(self._file, info_json, complete=False)
            self._datasets = _create_datasets(self._file, self._coordinate_names, specs)
            self._file.swmr_mode = True
            self._file.flush()
        except BaseException:
            self._file.close()
            raise
        self._last_flush = time.monotonic()

    @property
    def rows(self) -> int:
        """Rows accepted so far (flushed or still buffered)."""
        return self._n_flushed + self._n_buffered

    @property
    def flushed_rows(self) -> int:
        """Rows already written to the file."""
        return self._n_flushed

    def _check_open(self):
        if self._closed:
            raise RuntimeError(f"ResultsWriter for {str(self.path)!r} is closed.")

    def _check_channel_keys(self, channel_values):
        if not isinstance(channel_values, Mapping):
            raise TypeError("`channel_values` must be a dict name -> values.")
        expected = {s.name for s in self._specs}
        if len(channel_values) != len(expected) or not expected.issuperset(channel_values):
            missing = sorted(expected.difference(channel_values))
            extra = sorted(set(channel_values).difference(expected))
            raise ValueError(
                f"`channel_values` must give exactly the writer's channels; "
                f"missing {missing}, unknown {extra}."
            )

    def append(self, t: float, q, v, lam, channel_values: dict) -> None:
        """Append one row. Raises ValueError naming the array or channel that has the wrong
        shape or holds NaN or inf; nothing of a rejected row is written."""
        self._check_open()
        self._check_channel_keys(channel_values)
        i = self._n_buffered
        row = self._buffer[i]
        values = {"t": t, "q": q, "v": v, "lam": lam}
        values.update({_ch(spec.name): channel_values[spec.name] for spec in self._specs})
        for key, value in values.items():
            shape = self._row_shapes[key]
            if np.shape(value) != shape:
                raise ValueError(
                    f"{_label(key)} must have shape {shape}, got shape {np.shape(value)}."
                )
            try:
                row[self._columns[key]] = value
            except (TypeError, ValueError) as exc:
                raise ValueError(f"{_label(key)} is not numeric: {exc}") from None
        if not np.isfinite(row).all():
            bad = [key for key, cols in self._columns.items() if not np.isfinite(row[cols]).all()]
            raise ValueError(
                f"{', '.join(_label(key) for key in bad)} holds NaN or inf at t = {float(t)!r}."
            )
        t_i = float(row[0])
        if t_i < self._t_last:
            raise ValueError(f"`t` = {t_i!r} is before the previous row's t = {self._t_last!r}.")
        self._t_last = t_i
        self._n_buffered += 1
        if (
            self._n_buffered == self.flush_every
            or time.monotonic() - self._last_flush >= self.flush_seconds
        ):
            self.flush()

    def append_block(self, t, q, v, lam, channel_values: dict) -> None:
        """Append ``n`` rows at once: ``t`` (n,), ``q`` (n, nq), ``v`` (n, nv),
        ``lam`` (n, nlam), channel values (n,) or (n, k). The whole block is checked before
        any of it is written."""
        self._check_open()
        self._check_channel_keys(channel_values)
        t = _as_float_array(t, "`t`")
        if t.ndim != 1:
            raise ValueError(f"`t` must be 1-dimensional, got shape {t.shape}.")
        n = t.shape[0]
        block = {"t": t, "q": q, "v": v, "lam": lam}
        block.update({_ch(s.name): channel_values[s.name] for s in self._specs})
        for key, value in block.items():
            label = _label(key)
            arr = _as_float_array(value, label)
            shape = (n, *self._row_shapes[key])
            if arr.shape != shape:
                raise ValueError(f"{label} must have shape {shape}, got shape {arr.shape}.")
            bad = ~np.isfinite(arr.reshape(n, -1)).all(axis=1)
            if bad.any():
                k = int(np.flatnonzero(bad)[0])
                raise ValueError(f"{label} holds NaN or inf in row {k} (t = {float(t[k])!r}).")
            block[key] = arr
        if n and (t[0] < self._t_last or np.any(np.diff(t) < 0.0)):
            raise ValueError("`t` must be non-decreasing and not before the previous row.")
        start = 0
        while start < n:
            take = min(n - start, self.flush_every - self._n_buffered)
            i = self._n_buffered
            for key, arr in block.items():
                self._buffer[i : i + take, self._columns[key]] = arr[start : start + take].reshape(
                    take, -1
                )
            self._n_buffered += take
            start += take
            if self._n_buffered == self.flush_every:
                self.flush()
        if n:
            self._t_last = float(t[-1])
        if self._n_buffered and time.monotonic() - self._last_flush >= self.flush_seconds:
            self.flush()

    def flush(self) -> None:
        """Write the buffered rows to the file and flush it to disk."""
        self._check_open()
        m = self._n_buffered
        if m:
            n0 = self._n_flushed
            # `t` last: a reader of a file killed mid-flush trusts only rows with finite t.
            for key in sorted(self._datasets, key=lambda k: k == "t"):
                ds = self._datasets[key]
                ds.resize(n0 + m, axis=0)
                rows = self._buffer[:m, self._columns[key]]
                ds[n0 : n0 + m] = rows if ds.ndim == 2 else rows[:, 0]
            self._n_flushed += m
            self._n_buffered = 0
        self._file.flush()
        self._last_flush = time.monotonic()

    def close(self, info_update: dict | None = None) -> None:
        """Flush, write the final info (status, message, stats) and mark the file complete.

        If neither the initial info nor `info_update` set a final status, the status
        becomes ``"finished"``. Closing twice does nothing.
        """
        if self._closed:
            return
        info = dict(self._info)
        info.update(info_update or {})
        if info.get("status") == "running":
            info["status"] = "finished"
        info.pop("complete", None)
        info_json = _info_json(info)  # before anything is closed, so a bad update can be redone
        try:
            self.flush()
        finally:
            self._file.close()
            self._closed = True
        # Attributes cannot change in SWMR mode: reopen the closed file to finish it.
        with h5py.File(self.path, "r+") as f:
            f.attrs["info"] = info_json
            f.attrs["complete"] = True
        self._info = info

    def __enter__(self) -> ResultsWriter:
        return self

    def __exit__(self, exc_type, exc, tb):
        if exc_type is None:
            self.close()
        elif not self._closed:
            self.close({"status": "failed", "message": f"{exc_type.__name__}: {exc}"})
        return False

    def __repr__(self) -> str:
        state = "closed" if self._closed else "open"
        return f"<ResultsWriter {str(self.path)!r}: {self.rows} rows, {state}>"


def _ch(name) -> str:
    """Internal key (the HDF5 path) of a channel, distinct from ``t``, ``q``, ``v``, ``lam``."""
    return CHANNEL_PREFIX + name


def _label(key) -> str:
    """How error messages name an internal key."""
    if key.startswith(CHANNEL_PREFIX):
        return f"channel {key[len(CHANNEL_PREFIX) :]!r}"
    return f"`{key}`"


def _as_float_array(value, label) -> np.ndarray:
    try:
        return np.array(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{label} is not a numeric array: {exc}") from None


def _check_coordinate_names(coordinate_names, widths) -> dict[str, list[str]]:
    if not isinstance(coordinate_names, Mapping):
        raise TypeError('`coordinate_names` must be a dict with keys "q", "v", "lam".')
    unknown = set(coordinate_names).difference(STATES)
    if unknown:
        raise ValueError(f"`coordinate_names` has unknown keys {sorted(unknown)}.")
    out = {}
    for key in STATES:
        if key not in coordinate_names:
            raise ValueError(f'`coordinate_names` lacks the key "{key}".')
        names = list(coordinate_names[key])
        if len(names) != widths[key] or not all(isinstance(s, str) for s in names):
            raise ValueError(
                f'`coordinate_names["{key}"]` must be {widths[key]} strings (one per column '
                f"of `{key}`), got {len(names)} items."
            )
        out[key] = names
    return out


def _check_channel_tree(names) -> None:
    """Channel names must be unique and no name may be a group of another."""
    seen = set()
    for name in names:
        if name in seen:
            raise ValueError(f"Channel {name!r} is defined twice.")
        seen.add(name)
    for name in names:
        parts = name.split("/")
        for k in range(1, len(parts)):
            prefix = "/".join(parts[:k])
            if prefix in seen:
                raise ValueError(
                    f"Channel {prefix!r} is also a group of channel {name!r}; HDF5 cannot "
                    "store both. Rename one, e.g. to f'{prefix}/value'."
                )


def _json_default(obj):
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.floating):
        return float(obj)
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"{type(obj).__name__} is not JSON-serialisable")


def _info_json(info) -> str:
    try:
        return json.dumps(info, default=_json_default)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"`info` is not JSON-serialisable: {exc}") from None


def _attr_str(value):
    return value.decode() if isinstance(value, bytes) else value


def _write_header(f, info_json, complete) -> None:
    f.attrs["format"] = FORMAT
    f.attrs["version"] = FORMAT_VERSION
    f.attrs["info"] = info_json
    f.attrs["complete"] = bool(complete)


def _create_datasets(f, coordinate_names, specs, data=None) -> dict[str, h5py.Dataset]:
    """Create ``t``, ``q``, ``v``, ``lam`` and the channel datasets, filled from `data` if
    given, else empty and resizable along axis 0 (for `ResultsWriter`)."""

    def create(group, key, width, data_key):
        if data is not None:
            return group.create_dataset(key, data=data[data_key])
        shape = (0,) if width is None else (0, width)
        # h5py refuses a chunk wider than a fixed axis of length 0: leave that axis free.
        maxshape = (None,) if width is None else (None, width or None)
        rows = max(MIN_CHUNK_ROWS, CHUNK_BYTES // (8 * max(width or 1, 1)))
        chunks = (rows,) if width is None else (rows, max(width, 1))
        fill = np.nan if key == "t" else 0.0
        return group.create_dataset(
            key, shape=shape, maxshape=maxshape, chunks=chunks, dtype="f8", fillvalue=fill
        )

    datasets = {}
    datasets["t"] = create(f, "t", None, "t")
    datasets["t"].attrs["unit"] = "s"
    for key in STATES:
        datasets[key] = create(f, key, len(coordinate_names[key]), key)
        datasets[key].attrs["names"] = json.dumps(coordinate_names[key])
    group = f.create_group("channels", track_order=True)
    group.attrs["names"] = json.dumps([s.name for s in specs])
    for spec in specs:
        width = len(spec.components) if spec.components else None
        ds = create(group, spec.name, width, _ch(spec.name))
        ds.attrs["name"] = spec.name
        ds.attrs["unit"] = spec.unit
        ds.attrs["components"] = json.dumps(list(spec.components))
        ds.attrs["description"] = spec.description
        datasets[_ch(spec.name)] = ds
    return datasets


def _open_for_reading(path: Path) -> h5py.File:
    """Open read-only; fall back to SWMR read for a file whose writer is open or was killed
    (HDF5 refuses a plain open while its superblock marks the file as being written)."""
    try:
        return h5py.File(path, "r")
    except OSError as plain_error:
        try:
            return h5py.File(path, "r", swmr=True)
        except OSError:
            raise ValueError(
                f"{str(path)!r} is not an fmbs results file: HDF5 cannot open it ({plain_error})."
            ) from None
