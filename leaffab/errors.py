"""The one exception type that the CLI turns into ``leaffab: error: ...`` and exit status 2."""


class LeaffabError(Exception):
    """A problem with the user's input: a design value, a data file, an option.

    The message is one line that names the offending file, key or column, so that the CLI can print
    it as is. Library code raises it for anything a user can fix; programming errors stay ordinary
    exceptions.
    """
