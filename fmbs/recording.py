"""What ``simulate`` keeps while it runs: the output points, their HDF5 stream, the progress.

``Recording.store_point`` evaluates the output channels of each stored point (outputs.py)
and passes them on in blocks of ``FLUSH_ROWS`` to a `ResultsWriter` (or to memory);
``Recording.finish`` ends the run with its status ("finished", "failed", "interrupted"),
moves the file into place (fmbs/writer.py, "File names") and returns the `Results`. A
Ctrl-C that arrives while a block is written waits until the block is complete, so an
interrupted run leaves every point it computed in a consistent file.
"""

import contextlib
import signal
import threading
import time

import numpy as np

from .outputs import OutputRecorder
from .results import Results
from .writer import ResultsWriter

FLUSH_ROWS = 256  # output points evaluated per block (HDF5 append and channel assembly)
MIN_RATE_SECONDS = 1.0  # [s] wall time over which the progress bar measures a rate for an ETA


@contextlib.contextmanager
def sigint_deferred():
    """Hold back a Ctrl-C (SIGINT) until the block ends, then raise it as the previous
    handler would (KeyboardInterrupt by default). Outside the main thread, where Python
    delivers no signals, the block runs as it is."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    received = []
    previous = signal.signal(signal.SIGINT, lambda sig, frame: received.append((sig, frame)))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        if received and callable(previous):
            previous(*received[0])


class Terminated(KeyboardInterrupt):
    """A run stopped by SIGTERM (`sigterm_stops`); it ends as a Ctrl-C does."""


@contextlib.contextmanager
def sigterm_stops(recording):
    """While a run goes (in the main thread), SIGTERM — a batch system's stop at its time
    limit, ``kill`` — ends it as Ctrl-C does, at its next output point or within
    integrate.solve.RETURN_STEPS steps: the handler only marks the recording (an exception
    raised in a signal handler can land in a weakref callback, where Python drops it), and
    `Recording.check_terminated` raises `Terminated`; the points so far go to
    ``<out>.interrupted.h5`` with status "interrupted". The earlier handler is put back after
    the run."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def mark(signum, frame):
        recording.terminated = True

    earlier = signal.signal(signal.SIGTERM, mark)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, earlier)


class Progress:
    """A tqdm bar over the simulated time [s] whose estimate of the time left (ETA) comes
    from the measured rate of simulated time per wall-clock second since the first point
    after ``t0``: none before that point (the time until then goes to compiling kernels and
    setting up) and none until ``MIN_RATE_SECONDS`` of wall time have been measured (the
    compiled integrator hands over its points in bursts)."""

    def __init__(self, desc, t0, t_end, *, clock=time.monotonic, file=None):
        from tqdm import tqdm

        self._bar = tqdm(total=float(t_end - t0), unit="s", desc=desc, file=file,
                         bar_format="{l_bar}{bar}| {n:.4g}/{total:.4g} s [{elapsed}{postfix}]")
        self._format = tqdm.format_interval
        self.t0, self.t_end = float(t0), float(t_end)
        self._t = self.t0
        self._start = None  # (wall, t) of the first point after t0
        self._clock = clock

    def eta(self, t, wall):
        """Seconds left at simulated time t and wall time `wall`; None without a rate."""
        if self._start is None:
            return None
        w0, t_start = self._start
        if wall - w0 < MIN_RATE_SECONDS or t <= t_start:
            return None
        return (self.t_end - t) * (wall - w0) / (t - t_start)

    def update(self, t):
        wall = self._clock()
        if self._start is None and t > self.t0:
            self._start = (wall, t)
        eta = self.eta(t, wall)
        if eta is not None:
            self._bar.set_postfix_str(f"ETA {self._format(eta)}", refresh=False)
        self._bar.update(t - self._t)
        self._t = t

    def close(self):
        self._bar.close()


class Recording:
    """The output side of one ``simulate`` run (module docstring). ``info`` is the run
    information written to the file; ``start`` adds what needs the finalized rows."""

    def __init__(self, system, *, out, progress, t0, t_end, info):
        self.system = system
        self.out = out
        self.progress = progress
        self.t0, self.t_end = t0, t_end
        self.info = dict(info)
        self.recorder = None
        self.writer = None
        self.bar = None
        self.points = []  # (t, q, v, lam, channel row) not yet flushed
        self.terminated = False  # set by a SIGTERM (sigterm_stops)
        self.blocks = []  # flushed blocks of an in-memory run: (t, q, v, lam, channels)
        self.t_last = None

    def start(self, state=None):
        """Build the channel recorder, open the HDF5 stream and the progress bar; returns
        ``info`` (simulate adds the switch log to it). ``state``: the run's switch state
        (system.SwitchState) on the rows of the results' multipliers; default the System's."""
        s = self.system
        self.recorder = OutputRecorder(s, state)
        rows = self.recorder.rows
        self.info.update(removed_constraint_equations=[f"{el}.{eq}" for el, eq in
                                                       s.removed_rows],
                         non_unique_reactions=self.recorder.non_unique, status="running")
        # the names of the results' layout (a switched run returns to its own rows at the end)
        self.names = s.coordinate_names(rows)
        if self.out is not None:
            self.writer = ResultsWriter(self.out, nq=s.nq, nv=s.nv, nlam=rows.size,
                                        coordinate_names=self.names,
                                        channel_specs=self.recorder.specs, info=self.info)
        if self.progress:
            self.bar = Progress(f"{s.name} ({self.info['formulation']})", self.t0, self.t_end)
        return self.info

    def check_terminated(self):
        """Raise `Terminated` once a SIGTERM has marked the recording (`sigterm_stops`; the
        integrator polls it at least every few hundred steps)."""
        if self.terminated:
            raise Terminated("SIGTERM")

    def store_point(self, t, q, v, lam):
        """Evaluate the channels at one stored point and keep it (`Terminated` instead once a
        SIGTERM has marked the recording)."""
        self.check_terminated()
        row = self.recorder.row(t, q, v, lam)
        # one append: a Ctrl-C lands before or after it, never between q and its channels
        self.points.append((t, q.copy(), v.copy(), lam.copy(), row))
        self.t_last = t
        if len(self.points) >= FLUSH_ROWS:
            self.flush()
        if self.bar is not None:
            self.bar.update(t)

    def flush(self):
        """Move the kept points to the HDF5 file (streaming) or to the in-memory blocks."""
        with sigint_deferred():
            points, self.points = self.points, []
            if not points:
                return
            t = np.array([p[0] for p in points])
            q, v = (np.array([p[k] for p in points]) for k in (1, 2))
            lam = np.array([p[3] for p in points]).reshape(len(points), -1)
            ch = self.recorder.channels([p[4] for p in points])
            if self.writer is not None:
                self.writer.append_block(t, q, v, lam, ch)
            else:
                self.blocks.append((t, q, v, lam, ch))

    def finish(self, status, message, **info):
        """End the run: flush, write the final ``info`` (status, message, ``info``), move the
        file into place. Returns ``(results, path)``: path None without ``out``; results
        None if the run stopped before its first point could be recorded."""
        with sigint_deferred():
            if self.bar is not None:
                self.bar.close()
            if self.recorder is None:
                return None, None
            try:
                self.flush()
            except ValueError as exc:  # e.g. a channel turned NaN in the last block
                status, message = "failed", f"{message}; the last output points: {exc}"
            self.info.update(status=status, message=message, **info)
            if self.writer is not None:
                path = self.writer.close(self.info)
                return Results.load(path), path
            return self._in_memory(), None

    def _in_memory(self):
        specs = self.recorder.specs
        if self.blocks:
            t, q, v, lam = (np.concatenate([b[k] for b in self.blocks]) for k in range(4))
        else:
            t = np.zeros(0)
            q, v, lam = (np.zeros((0, len(self.names[k]))) for k in ("q", "v", "lam"))
        channels = {}
        for spec in specs:
            parts = [b[4][spec.name] for b in self.blocks]
            channels[spec.name] = (spec, np.concatenate(parts) if parts else
                                   np.zeros((0, *spec.row_shape)))
        return Results.from_arrays(t, q, v, lam, channels, self.info,
                                   coordinate_names=self.names)
