"""Importing libraries that read the user's home configuration, so that an unreadable or odd home
folder never makes leaffab fail.

ezdxf reads ``$XDG_CONFIG_HOME/ezdxf/ezdxf.ini`` (or ``~/.config/ezdxf/ezdxf.ini``), then
``./ezdxf.ini``, then ``$EZDXF_CONFIG_FILE``, once, when it is first imported (ezdxf docs, "Global
Options Object"). ``Path.exists`` raises on a home folder that cannot be searched or whose path
is too long, and a config file that is not UTF-8 makes ezdxf call ``exit(1)``. leaffab's DXF
output uses no option from those files, and the same design must give the same bytes on every
machine, so the home configuration is skipped (``XDG_CONFIG_HOME`` points at a path that cannot
exist, for the import only); a broken ``./ezdxf.ini`` or ``$EZDXF_CONFIG_FILE`` is reported in
one line.

Pointing ``XDG_CONFIG_HOME`` elsewhere and catching ezdxf's stdout change the whole process, so
they must not happen while other threads run: the import holds :data:`_IMPORT_LOCK`, and the web
server imports ezdxf before it starts any thread (:func:`leaffab.web.server.prepare`).
"""

from __future__ import annotations

import contextlib
import io
import os
import sys
import threading

from leaffab.errors import LeaffabError

_IMPORT_LOCK = threading.Lock()
"""Held while the environment and stdout are swapped for the import."""

_NOWHERE = os.path.join(os.devnull, "leaffab-skips-this")
"""A path below /dev/null: it cannot exist, and ``Path.exists`` says so without raising."""


def _purge() -> None:
    for name in [m for m in sys.modules if m == "ezdxf" or m.startswith("ezdxf.")]:
        del sys.modules[name]


def _import_with(env: dict[str, str]):
    saved = {k: os.environ.get(k) for k in env}
    os.environ.update(env)
    said = io.StringIO()
    try:
        # ezdxf prints its complaint about a config file to stdout before exit(1): keep it for
        # the one-line error instead of mixing it into leaffab's output.
        with contextlib.redirect_stdout(said):
            import ezdxf

        return ezdxf
    except SystemExit:
        _purge()
        raise _ConfigError((said.getvalue().strip().splitlines() or ["exit"])[0]) from None
    except BaseException:
        _purge()
        raise
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


class _ConfigError(Exception):
    pass


def import_ezdxf():
    """The ``ezdxf`` module, imported without the user's home configuration; if its font cache
    in the home folder (``~/.cache/ezdxf``) or its font folder (``~/.fonts``) cannot be read,
    without the home folder at all (ezdxf then builds its font list in memory from the system fonts)."""
    if "ezdxf" in sys.modules:
        return sys.modules["ezdxf"]
    with _IMPORT_LOCK:
        if "ezdxf" in sys.modules:
            return sys.modules["ezdxf"]
        return _import_once()


def _import_once():
    try:
        try:
            return _import_with({"XDG_CONFIG_HOME": _NOWHERE})
        except OSError:
            # The home folder itself is unusable: ezdxf also looks for fonts in ~/.fonts.
            return _import_with({"XDG_CONFIG_HOME": _NOWHERE, "XDG_CACHE_HOME": _NOWHERE, "HOME": _NOWHERE})
    except (OSError, UnicodeDecodeError, _ConfigError) as exc:
        where = os.environ.get("EZDXF_CONFIG_FILE") or "./ezdxf.ini"
        raise LeaffabError(f"{where}: ezdxf cannot read its configuration ({exc}); move or fix it") from None
