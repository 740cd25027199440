"""The generated sources that ship with the package are what the package's sources generate.

A first run compiles them instead of deriving the equations (the README's main command needs
them). If a component, a model, the code generator or the Kane derivation changes, these tests
fail until ``backhand regenerate-shipped`` has rewritten them."""

import re

import numpy as np
import pytest

from backhand.loads import kane
from backhand.mechanics import codegen, kernels
from backhand.models.backhand import FACTORIES, SHIPPED


def _recorded_hash(text: str) -> str:
    return re.search(r'^SOURCE_HASH = "([0-9a-f]+)"', text, re.M).group(1)


@pytest.mark.parametrize("key", sorted(SHIPPED))
def test_shipped_model_is_current(key):
    text = (codegen.SHIPPED / f"{key}.py").read_text()
    assert _recorded_hash(text) == codegen.source_hash(), "run `backhand regenerate-shipped`"
    assert codegen.shipped_source(key) == text


def test_shipped_kane_module_is_current():
    text = (codegen.SHIPPED / "kane-chain.py").read_text()
    assert _recorded_hash(text) == kane.source_hash(), "run `backhand regenerate-shipped`"


@pytest.mark.slow
@pytest.mark.parametrize("key", sorted(SHIPPED))
def test_regenerating_gives_the_shipped_model(key):
    shipped = (codegen.SHIPPED / f"{key}.py").read_text()
    fresh = codegen.generate_in_child(FACTORIES[key])
    if fresh == shipped:
        return
    # Another sympy may print the same equations in another order: then they must agree in value.
    old, new = kernels.python_functions(shipped), kernels.python_functions(fresh)
    names = ("COORDINATES", "PARAMETERS", "INPUTS", "OUTPUTS")
    assert [old[k] for k in names] == [new[k] for k in names]
    rng = np.random.default_rng(1)
    n = len(old["COORDINATES"])
    for _ in range(5):
        y, p, x = rng.normal(size=2 * n) * 0.05, rng.uniform(0.5, 1.5, len(old["PARAMETERS"])), rng.normal(
            size=len(old["INPUTS"]))
        (mass_a, force_a), (mass_b, force_b) = (np.zeros(n * n), np.zeros(n)), (np.zeros(n * n), np.zeros(n))
        old["model_terms"](0.0, y, p, x, mass_a, force_a)
        new["model_terms"](0.0, y, p, x, mass_b, force_b)
        np.testing.assert_allclose(np.concatenate([mass_a, force_a]), np.concatenate([mass_b, force_b]),
                                   rtol=1e-8, atol=1e-10)
