"""The one exception type that the CLI turns into ``leaffab: error: ...`` and exit status 2."""

from contextlib import contextmanager


class LeaffabError(Exception):
    """A problem with the user's input: a design value, a data file, an option.

    The message is one line that names the offending file, key or column, so that the CLI can print
    it as is. Library code raises it for anything a user can fix; programming errors stay ordinary
    exceptions.
    """


class Interrupted(BaseException):
    """SIGTERM or SIGHUP, raised like KeyboardInterrupt for SIGINT so that the same cleanup runs
    (staged outputs removed) before the CLI exits with 128 + the signal number."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


@contextmanager
def naming_design_file(design):
    """Prefix the design file to a :class:`LeaffabError` raised inside, so that an error about a
    design value (``[fabrication] kerf_mm ...``, ``crease sub A1-D1 ...``) names the file too.

    Messages about a command-line option (``--kerf ...``) or already naming a file stay as they are.
    """
    try:
        yield
    except LeaffabError as exc:
        source = getattr(design, "source", None)
        msg = str(exc)
        if source is None or msg.startswith(("--", str(source))):
            raise
        # the same type (a Refusal stays one, so a caller can still tell a physical refusal from
        # other bad input), with what the raiser attached (a suggested change, the crease)
        named = type(exc).__new__(type(exc), f"{source}: {msg}")
        named.__dict__.update(exc.__dict__)
        named.args = (f"{source}: {msg}",)
        raise named from None
