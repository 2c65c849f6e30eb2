"""Edits of a design file that keep the user's text: comments, blank lines, key order, quoting.

A command that writes a design a user started from (``leaffab tune -o``) changes only the values it
means to change, in the user's own file text, through tomlkit (a maintained TOML library that
round-trips a document exactly); everything else stays byte for byte. A value's trailing comment
stays with it. A table the file does not have is appended at its end.

A ``[calibration] data`` path is relative to the design file (the README's design-file reference),
so a design written into another folder gets the path re-expressed from there
(:func:`leaffab.design.template.data_path_for`).
"""

from __future__ import annotations

from typing import Any

from leaffab.errors import LeaffabError


def edit_design_text(text: str, values: dict[str, dict[str, Any]], *, where: str) -> str:
    """``text`` with ``[section] key = value`` set for each entry of ``values`` (``{"pet":
    {"gap_mm": 12.0}}``; dotted sections such as ``creases.boundary`` are nested tables).

    >>> print(edit_design_text('[pet]\\ngap_mm = 11.5  # bridges\\n', {"pet": {"gap_mm": 9.0}}, where="x"), end="")
    [pet]
    gap_mm = 9.0  # bridges
    """
    import tomlkit
    from tomlkit.exceptions import TOMLKitError

    bom = text.startswith("\ufeff")
    try:
        doc = tomlkit.parse(text[1:] if bom else text)
    except TOMLKitError as exc:
        raise LeaffabError(f"{where}: not a TOML file ({exc})") from None
    for section, keys in values.items():
        table = doc
        for part in section.split("."):
            if part not in table:
                table[part] = tomlkit.table()
            table = table[part]
            if not isinstance(table, dict):
                raise LeaffabError(f"{where}: [{section}] is not a table")
        for key, value in keys.items():
            new = tomlkit.item(value)
            old = table.get(key)
            trivia = getattr(old, "trivia", None)
            if trivia is not None and trivia.comment:
                new.trivia.comment_ws, new.trivia.comment = trivia.comment_ws, trivia.comment
            table[key] = new
    out = tomlkit.dumps(doc)
    return ("\ufeff" + out) if bom else out


def edited_design_files(design, values: dict[str, dict[str, Any]], *, destination) -> dict:
    """The files of ``design`` written to ``destination`` with ``values`` changed
    (:func:`edit_design_text` on the design's own file, comments kept; the schema's full dump for
    a design that has no file): the design file, and the test data it names when that has to be
    copied beside it (:func:`leaffab.design.template.data_path_for`). The written design is loaded
    back before anything is returned, so a command never writes a design it cannot read."""
    from pathlib import Path

    from leaffab.design.loader import design_from_dict, dump_design, parse_toml
    from leaffab.design.template import data_path_for
    from leaffab.inputfiles import not_inputs, read_input

    destination = Path(destination)
    values = {k: dict(v) for k, v in values.items()}
    files: dict = {}
    if design.source is not None:
        where = str(design.source)
        text = read_input(Path(design.source), what="design file").decode("utf-8-sig")
        if design.calibration is not None:
            path_text, files = data_path_for(Path(design.calibration.data), destination)
            values.setdefault("calibration", {})["data"] = path_text
    else:
        where = "<design>"
        text = dump_design(design, relative_to=destination.parent)
    out = edit_design_text(text, values, where=where)
    with not_inputs():  # an output of this run, and so may be the copy of its data
        design_from_dict(parse_toml(out.encode("utf-8"), where=str(destination)), source=destination)
    return {destination: out.encode("utf-8"), **files}
