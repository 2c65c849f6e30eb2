"""Every docstring example in the installed package runs and gives what it shows; every module of
the package imports."""

import doctest
import importlib
import pkgutil

import pytest

import leaffab

MODULES = sorted(m.name for m in pkgutil.walk_packages(leaffab.__path__, "leaffab.") if not m.name.endswith("__main__"))


def _examples(name: str) -> int:
    module = importlib.import_module(name)
    return sum(len(t.examples) for t in doctest.DocTestFinder().find(module))


WITH_EXAMPLES = [name for name in MODULES if _examples(name)]


def test_every_module_imports_and_the_examples_are_found():
    # a module without examples has nothing for doctest to run; importing it is its whole check
    for name in MODULES:
        importlib.import_module(name)
    assert {"leaffab.asbuilt.views", "leaffab.prediction.threshold", "leaffab.atomic"} <= set(WITH_EXAMPLES)


@pytest.mark.parametrize("name", WITH_EXAMPLES)
def test_docstring_examples_run(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS, report=False)
    assert result.attempted > 0 and result.failed == 0, f"{result.failed} of {result.attempted} examples failed in {name}"
