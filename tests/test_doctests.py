"""The docstring examples of the package run, and show what the code does.

The equivalent of ``pytest --doctest-modules osmag_wifi_spec``, as a test of its own so that the
plain ``python3 -m pytest`` of the README and CI runs them; the module list comes from the
package, so a new module's examples run too.
"""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import osmag_wifi_spec

# __main__ runs the CLI on import.
_SKIP = {"osmag_wifi_spec.__main__"}
MODULES = sorted(
    name
    for _, name, _ in pkgutil.walk_packages(osmag_wifi_spec.__path__, prefix="osmag_wifi_spec.")
    if name not in _SKIP
)


def test_the_package_has_doctests() -> None:
    total = 0
    for name in MODULES:
        module = importlib.import_module(name)
        total += sum(len(t.examples) for t in doctest.DocTestFinder().find(module))
    assert total >= 30, total


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name: str) -> None:
    module = importlib.import_module(name)
    result = doctest.testmod(
        module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE, report=False, verbose=False
    )
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples in {name} fail: python -m doctest -v {module.__file__}"
