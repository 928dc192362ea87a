"""The case store of a campaign folder: one HDF5 result per case, its status, resume.

``<folder>/<key>.h5`` is a finished case. It is written under a temporary name and renamed
into place only when complete (fmbs.files.replaced_atomically), so a case killed at any point
leaves no result, only possibly a hidden ``.<key>.h5.*.tmp`` that the next run removes. Its
root attributes ``campaign_key``, ``campaign_case`` (the case's canonical JSON, Case.spec) and
``campaign_seed`` tie it to the case: a file whose key or seed differ from the case's is stale
and is run again. ``<folder>/<key>.failed.json`` records a case that raised: the exception's
type, message and traceback, the worker's pid and host. ``<folder>/.attempts/<key>`` gets one
line per start of the case (pid), over every run of the campaign, so a case restarted after
its worker died, or after the campaign was killed, is counted as retried.
"""

from __future__ import annotations

import json
import os
import socket
from pathlib import Path

import h5py

from ..files import replaced_atomically
from .cases import canonical_json

__all__ = ["CaseStore", "FINISHED", "FAILED", "PENDING"]

FINISHED, FAILED, PENDING = "finished", "failed", "pending"


class CaseStore:
    """The files of the cases of one campaign folder (module docstring)."""

    def __init__(self, folder):
        self.folder = Path(folder)
        if self.folder.exists() and not self.folder.is_dir():
            raise ValueError(f"campaign output '{self.folder}' is a file, not a folder.")

    def result_path(self, key) -> Path:
        return self.folder / f"{key}.h5"

    def failed_path(self, key) -> Path:
        return self.folder / f"{key}.failed.json"

    def attempts_path(self, key) -> Path:
        return self.folder / ".attempts" / key

    def prepare(self):
        """Create the folder; remove the temporary files of cases killed mid-write."""
        self.folder.mkdir(parents=True, exist_ok=True)
        for tmp in self.folder.glob(".*.tmp"):
            tmp.unlink(missing_ok=True)

    def status(self, case) -> str:
        """FINISHED (a complete result of this key and seed), FAILED (a failure record of
        this key) or PENDING."""
        if self.is_finished(case):
            return FINISHED
        return FAILED if self.failed_path(case.key).is_file() else PENDING

    def is_finished(self, case) -> bool:
        path = self.result_path(case.key)
        if not path.is_file():
            return False
        try:
            with h5py.File(path, "r") as f:
                return (f.attrs.get("campaign_key") == case.key
                        and f.attrs.get("campaign_seed") == canonical_json(case.spec()["seed"])
                        and f.attrs.get("campaign_status") == FINISHED)
        except OSError:  # not an HDF5 file (a foreign or damaged file): run the case again
            return False

    def write(self, case, fill):
        """Write the result of ``case``: ``fill(tmp_path)`` writes the HDF5 file (it may
        create it or leave it to be created here), then the campaign attributes are added and
        the file is renamed into place; the failure record of the key, if any, is removed."""
        with replaced_atomically(self.result_path(case.key)) as tmp:
            fill(tmp)
            with h5py.File(tmp, "a") as f:
                f.attrs["campaign_key"] = case.key
                f.attrs["campaign_case"] = canonical_json(case.spec())
                f.attrs["campaign_seed"] = canonical_json(case.spec()["seed"])
                f.attrs["campaign_status"] = FINISHED
        self.failed_path(case.key).unlink(missing_ok=True)

    def record_failure(self, case, exc_type, message, tb, attempts=None):
        """``<key>.failed.json``: the case, the exception type, message and traceback."""
        record = {"key": case.key, "name": case.name, "exception": exc_type,
                  "message": message, "traceback": tb, "pid": os.getpid(),
                  "host": socket.gethostname(), "attempts": attempts, "case": case.spec()}
        self.folder.mkdir(parents=True, exist_ok=True)
        with replaced_atomically(self.failed_path(case.key)) as tmp:
            tmp.write_text(json.dumps(record, indent=1))

    def failure(self, key) -> dict | None:
        p = self.failed_path(key)
        return json.loads(p.read_text()) if p.is_file() else None

    def start_attempt(self, case) -> int:
        """Count a start of ``case`` (one line, this pid); returns the starts so far."""
        p = self.attempts_path(case.key)
        p.parent.mkdir(parents=True, exist_ok=True)
        with open(p, "a") as f:
            f.write(f"{os.getpid()}\n")
        return self.attempts(case.key)

    def attempts(self, key) -> int:
        p = self.attempts_path(key)
        return len(p.read_text().split()) if p.is_file() else 0
