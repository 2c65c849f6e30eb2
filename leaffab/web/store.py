"""In-memory, content-addressed store of uploaded test data and of calibrations made from them.

Designs are never kept on the server: every request carries its whole design, so two tabs cannot
mix them. Only the test-data bytes (up to a few MB, too large to resend on every keystroke) are
kept, keyed by their SHA-256, so a key names exactly one content and a tab can only refer to data
it uploaded (or that the server was started with). Both stores are bounded; the oldest entry goes.
"""

from __future__ import annotations

import hashlib
import re
import threading
from collections import OrderedDict
from dataclasses import dataclass

MAX_ENTRIES = 8
_SAFE = re.compile(r"[^A-Za-z0-9._-]+")


def safe_name(name: str, default: str = "data.csv") -> str:
    """A plain file name for a client-supplied label: its last path part, other characters
    replaced, never empty, never hidden. Used only as a name inside a temporary folder and in
    outputs, never to reach a file the client chose."""
    base = re.split(r"[\\/]", name or "")[-1]
    base = _SAFE.sub("_", base).strip("._")[:80]
    return base or default


@dataclass(frozen=True)
class DataFile:
    """Uploaded test data: its safe file name, bytes and SHA-256 (the key)."""

    name: str
    content: bytes
    sha256: str


class Store:
    """Test data by key and calibration results by (key, fixture values); thread-safe, bounded."""

    def __init__(self, max_entries: int = MAX_ENTRIES):
        self._max = max_entries
        self._lock = threading.Lock()
        self._data: OrderedDict[str, DataFile] = OrderedDict()
        self._cal: OrderedDict[tuple, object] = OrderedDict()

    def _put(self, table: OrderedDict, key, value) -> None:
        with self._lock:
            table[key] = value
            table.move_to_end(key)
            while len(table) > self._max:
                table.popitem(last=False)

    def _get(self, table: OrderedDict, key):
        with self._lock:
            value = table.get(key)
            if value is not None:
                table.move_to_end(key)
            return value

    def add(self, name: str, content: bytes) -> DataFile:
        """Keep ``content`` under its SHA-256 with the label's safe name; the key includes the name
        because the name ends up in the calibration's outputs."""
        digest = hashlib.sha256(content).hexdigest()
        entry = DataFile(safe_name(name), content, digest)
        self._put(self._data, self.key(entry), entry)
        return entry

    @staticmethod
    def key(entry: DataFile) -> str:
        return hashlib.sha256(f"{entry.sha256}/{entry.name}".encode()).hexdigest()

    def get(self, key: str) -> DataFile | None:
        return self._get(self._data, key) if isinstance(key, str) else None

    def calibration(self, key: tuple):
        return self._get(self._cal, key)

    def keep_calibration(self, key: tuple, result) -> None:
        self._put(self._cal, key, result)
