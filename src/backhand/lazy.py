"""Names a package offers but imports only on first use (PEP 562's module ``__getattr__``).

A package keeps a table ``_LAZY = {name: (module, attribute)}``, the module relative to the
package or absolute (``backhand.``...), the attribute ``None`` for the module itself, and ends
with ``__getattr__, __dir__ = lazy_names(__name__, _LAZY)``. The table stays literal text in the
package so that the import test (tests/architecture/test_imports.py) sees every tie it makes.
"""

import importlib
import sys


def lazy_names(package: str, table: dict[str, tuple[str, str | None]]):
    """The ``__getattr__`` and ``__dir__`` of ``package`` for the names in ``table``."""

    def __getattr__(name: str):
        if name not in table:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        module_name, attribute = table[name]
        module = importlib.import_module(module_name if module_name.startswith("backhand.")
                                         else f"{package}.{module_name}")
        value = module if attribute is None else getattr(module, attribute)
        setattr(sys.modules[package], name, value)  # the next use is an ordinary attribute
        return value

    def __dir__():
        namespace = sys.modules[package].__dict__
        return sorted(set(namespace) | set(namespace.get("__all__", ())))

    return __getattr__, __dir__
