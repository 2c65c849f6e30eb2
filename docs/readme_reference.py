"""Keep the README's generated parts true: ``python docs/readme_reference.py`` rewrites them.

The design-file reference between the ``<!-- design-reference -->`` markers comes from
:mod:`leaffab.design.schema`; a test fails when the README is out of date.
"""

from pathlib import Path

from leaffab.design.schema import reference_markdown

README = Path(__file__).resolve().parent.parent / "README.md"
START, END = "<!-- design-reference:start -->", "<!-- design-reference:end -->"


def render(text: str) -> str:
    head, rest = text.split(START, 1)
    _, tail = rest.split(END, 1)
    return f"{head}{START}\n{reference_markdown()}\n{END}{tail}"


if __name__ == "__main__":
    README.write_text(render(README.read_text()))
