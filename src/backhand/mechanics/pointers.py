"""How compiled model functions are called: C functions of raw array addresses.

Every model's three functions (its *kernels*), whichever compiler made them (LLVM through
``mechanics.kernels``, or numba as ``cfunc``\\ s in the generated module), have these signatures,
so one integrator (``mechanics.dopri``), compiled once for all models, calls any of them through a
pointer:

    terms(t, y, p, x, mass, accel)   the mass matrix (upper triangle, row-major n x n) and the
                                     accelerations (the kernel solves for them)
    events(t, y, p, x, g)            the event functions
    outputs(t, y, p, x, ydot, out)   the named outputs

Each array argument is the address of the first element of a contiguous float64 array.
"""

import numba.experimental.function_type  # noqa: F401  (registers numba's typing of Kernel objects)
from numba import types
from numba.core.extending import intrinsic

TERMS = types.void(types.float64, *[types.uintp] * 5)
EVENTS = types.void(types.float64, *[types.uintp] * 4)
OUTPUTS = types.void(types.float64, *[types.uintp] * 5)
SIGNATURES = (TERMS, EVENTS, OUTPUTS)


@intrinsic
def as_pointer(typingctx, address):
    """A float64 pointer from an address (numba has no cast from an integer to a pointer)."""
    signature = types.CPointer(types.float64)(address)

    def codegen(context, builder, sig, args):
        return builder.inttoptr(args[0], context.get_value_type(sig.return_type))

    return signature, codegen


class Kernel(types.WrapperAddressProtocol):
    """A compiled function at an address, as numba's first-class function type takes it."""

    def __init__(self, address: int, signature, owner=None):
        self._address, self._signature = int(address), signature
        self.owner = owner  # what keeps the machine code alive

    def __wrapper_address__(self) -> int:
        return self._address

    def signature(self):
        return self._signature
