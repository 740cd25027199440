"""Hand-built LLVM IR and its machine code: the small builder that ``mechanics.dopri_ir`` (the
integrator) and ``muscles.sharing_ir`` (the force sharing) are written with, and the one route by
which such a module's entry points are loaded (``load``; compiled and kept in the model cache as
the models' kernels are, ``mechanics.kernels.machine_code``).

Why by hand: these are loops over a few arrays that numba compiles in seconds on a first run, while
llvmlite (numba's own LLVM binding) compiles the same loops written as IR in a fraction of one. Called
through ``ctypes``, which releases the interpreter lock.
"""

from __future__ import annotations

import ctypes
import threading
from contextlib import contextmanager

# C signatures as text: "d" a double, "i" an int64, "p" an address (an int64 in the IR), "v" nothing.
CTYPES = {"d": ctypes.c_double, "i": ctypes.c_int64, "p": ctypes.c_void_p, "v": None}


class Builder:
    """LLVM IR for one function, with the few structured-control helpers hand-built code needs."""

    def __init__(self, ir, module, name, result, arguments):
        self.ir = ir
        self.f64, self.i64, self.i8 = ir.DoubleType(), ir.IntType(64), ir.IntType(8)
        kinds = {"d": self.f64, "i": self.i64, "p": self.i64, "v": ir.VoidType()}
        self.function = ir.Function(module, ir.FunctionType(kinds[result], [kinds[a] for a in arguments]), name=name)
        self.module = module
        self.entry = self.function.append_basic_block("entry")
        self.b = ir.IRBuilder(self.entry)

    def const(self, value: float):
        return self.ir.Constant(self.f64, float(value))

    def int(self, value: int):
        return self.ir.Constant(self.i64, int(value))

    def var(self, initial, name=""):
        """A mutable local (LLVM promotes it to a register)."""
        with self.b.goto_block(self.entry):
            if self.entry.instructions:
                self.b.position_before(self.entry.instructions[0])
            slot = self.b.alloca(initial.type, name=name)
        self.b.store(initial, slot)
        return slot

    def pointer(self, address, kind="d"):
        element = {"d": self.f64, "i": self.i64, "b": self.i8}[kind]
        return self.b.inttoptr(address, element.as_pointer())

    def at(self, base, index):
        return self.b.gep(base, [index if not isinstance(index, int) else self.int(index)])

    def load(self, base, index):
        return self.b.load(self.at(base, index))

    def store(self, value, base, index):
        self.b.store(value, self.at(base, index))

    def call(self, name, *operands):
        fn = self.module.declare_intrinsic(f"llvm.{name}", [self.f64])
        return self.b.call(fn, list(operands))

    def maximum(self, a, b):  # Python's max(a, b): a unless b is larger
        return self.b.select(self.b.fcmp_ordered(">", b, a), b, a)

    def minimum(self, a, b):  # Python's min(a, b): a unless b is smaller
        return self.b.select(self.b.fcmp_ordered("<", b, a), b, a)

    @contextmanager
    def loop(self, count, start=0):
        """``for i in range(start, count)``: yields i (an i64 value)."""
        i = self.var(self.int(start) if isinstance(start, int) else start)
        head = self.function.append_basic_block("loop")
        body = self.function.append_basic_block("body")
        done = self.function.append_basic_block("done")
        self.b.branch(head)
        self.b.position_at_end(head)
        index = self.b.load(i)
        self.b.cbranch(self.b.icmp_signed("<", index, count), body, done)
        self.b.position_at_end(body)
        yield index
        self.b.store(self.b.add(index, self.int(1)), i)
        self.b.branch(head)
        self.b.position_at_end(done)

    @contextmanager
    def while_(self, condition):
        """``while condition():`` (a callable emitting the test in the loop's head)."""
        head = self.function.append_basic_block("while")
        body = self.function.append_basic_block("while_body")
        done = self.function.append_basic_block("while_done")
        self.b.branch(head)
        self.b.position_at_end(head)
        self.b.cbranch(condition(), body, done)
        self.b.position_at_end(body)
        yield
        self.b.branch(head)
        self.b.position_at_end(done)



_LOADED: dict[str, dict] = {}  # prefix -> its entry points
_GUARD = threading.Lock()


def load(prefix: str, translate, signatures: dict[str, tuple[str, str]]) -> dict:
    """The entry points ``{prefix}_{name}`` of one IR module as ctypes functions, its machine code
    from :func:`backhand.mechanics.kernels.machine_code` (compiled from ``translate(prefix)``, the
    module's IR text, when the model cache lacks it)."""
    from backhand.mechanics import kernels

    with _GUARD:
        if prefix not in _LOADED:
            engine = kernels.machine_code(prefix, lambda: translate(prefix))
            entries = {}
            for name, (result, arguments) in signatures.items():
                function_type = ctypes.CFUNCTYPE(CTYPES[result], *(CTYPES[a] for a in arguments))
                entries[name] = function_type(kernels.function_address(engine, f"{prefix}_{name}"))
            _LOADED[prefix] = entries
        return _LOADED[prefix]
