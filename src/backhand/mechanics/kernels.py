"""A generated model's functions compiled straight to machine code with LLVM (the default).

Written by hand because no library does it fast enough: numba spends most of a first run type-
inferring and lowering the ~15 000 scalar operations of the racket's mass matrix and forcing
(about 50 s on a 2-core machine), while the same operations as LLVM IR, onto which they map one to
one, compile in about 2 s. The printed Python source of a generated module stays the one
definition of a model: its three straight-line functions (``model_terms``, ``model_events``,
``model_outputs``) are translated here from that source into LLVM IR, compiled with llvmlite
(numba's own LLVM binding), kept in the model cache as machine code for this CPU, and handed to the
one integrator (``mechanics.dopri_ir``, or numba's ``mechanics.dopri``) as function pointers.
``BACKHAND_COMPILER=numba`` compiles the same functions with numba instead, as the ``cfunc``
functions the generated module declares (the reference: the same expressions, other rounding).

The translator takes only what codegen's printer emits (names, float constants, ``+ - * / **``,
unary minus, ``math.sin cos sqrt exp``, ``abs max min``, conditional expressions on comparisons,
indexing by integer constants, the arrays bound by ``carray``) and refuses anything else by name.
"""

from __future__ import annotations

import ast
import hashlib
import os
import sys
import threading

from backhand.mechanics import cache

# The kernels of a model: (name, source function, whether fast-math as numba compiles it, arrays
# read, arrays written), in the order of ``pointers.SIGNATURES``.
KERNELS = (
    ("terms", "model_terms", True, ("y", "p", "x"), ("mass", "accel")),
    ("events", "model_events", False, ("y", "p", "x"), ("g",)),
    ("outputs", "model_outputs", False, ("y", "p", "x", "ydot"), ("out",)),
)
_UNARY = {"math.sin": "sin", "math.cos": "cos", "math.sqrt": "sqrt", "math.exp": "exp", "abs": "fabs",
          "math.fabs": "fabs", "math.log": "log"}
_COMPARE = {ast.Lt: "<", ast.LtE: "<=", ast.Gt: ">", ast.GtE: ">=", ast.Eq: "==", ast.NotEq: "!="}


def compiler() -> str:
    """The compiler of generated models: ``llvm`` (default) or ``numba`` (the reference)."""
    choice = os.environ.get("BACKHAND_COMPILER", "llvm").strip() or "llvm"
    if choice not in ("llvm", "numba"):
        from backhand.errors import InputError

        raise InputError("BACKHAND_COMPILER", f"unknown compiler {choice!r}", "use llvm (the default) or numba")
    return choice


def symbol_prefix(source: str) -> str:
    """The kernels' symbol names: unique to the generated source and to this translator."""
    digest = hashlib.sha256(source.encode())
    digest.update(cache.source_digest(["mechanics/kernels.py"]).encode())
    return f"backhand_{digest.hexdigest()[:16]}"


def _call_name(node) -> str | None:
    """``math.sin`` or ``abs`` for a call of a (dotted) name, else None."""
    if not isinstance(node, ast.Call):
        return None
    func = node.func
    if isinstance(func, ast.Name):
        return func.id
    if isinstance(func, ast.Attribute) and isinstance(func.value, ast.Name):
        return f"{func.value.id}.{func.attr}"
    return None


class _Function:
    """One kernel's IR, built statement by statement from the Python function's body."""

    def __init__(self, ir, module, name, fast, reads, writes, source: ast.FunctionDef):
        self.ir = ir
        self.flags = ("fast",) if fast else ()
        double, i64 = ir.DoubleType(), ir.IntType(64)
        self.double, self.i64 = double, i64
        names = [a.arg for a in source.args.args]
        if names != ["t", *[f"{a}_at" for a in (*reads, *writes)]]:
            raise NotImplementedError(f"the arguments ({', '.join(names)}) of {source.name}")
        function = ir.Function(module, ir.FunctionType(ir.VoidType(), [double] + [i64] * (len(names) - 1)), name=name)
        self.module, self.builder = module, ir.IRBuilder(function.append_basic_block("entry"))
        self.values = {"t": function.args[0]}
        self.addresses = dict(zip(names[1:], function.args[1:], strict=True))
        self.arrays, self.columns = {}, {}  # bound by carray statements: pointer, row length
        self.reads, self.writes = set(reads), set(writes)

    def _call(self, name, operands):
        fn = self.module.declare_intrinsic(f"llvm.{name}", [self.double])  # declared once, then found
        return self.builder.call(fn, operands, fastmath=self.flags)

    def _address(self, node: ast.Subscript):
        array = node.value.id if isinstance(node.value, ast.Name) else None
        if array not in self.arrays:
            raise NotImplementedError(f"indexing {array or 'an expression'} on line {node.lineno}")
        index = node.slice
        parts = index.elts if isinstance(index, ast.Tuple) else [index]
        if not all(isinstance(e, ast.Constant) and isinstance(e.value, int) for e in parts):
            raise NotImplementedError(f"the index on line {node.lineno}")
        if len(parts) != (2 if array in self.columns else 1):
            raise NotImplementedError(f"the index on line {node.lineno}")
        flat = parts[0].value * self.columns[array] + parts[1].value if len(parts) == 2 else parts[0].value
        return array, self.builder.gep(self.arrays[array], [self.ir.Constant(self.i64, flat)])

    def value(self, node):
        b, f = self.builder, self.flags
        if isinstance(node, ast.Name):
            if node.id not in self.values:
                raise NotImplementedError(f"the name {node.id}")
            return self.values[node.id]
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
            return self.ir.Constant(self.double, float(node.value))
        if isinstance(node, ast.Subscript):
            array, address = self._address(node)
            if array not in self.reads:
                raise NotImplementedError(f"reading {array}")
            return b.load(address)
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
            operand = self.value(node.operand)
            return b.fneg(operand, flags=f) if isinstance(node.op, ast.USub) else operand
        if isinstance(node, ast.BinOp):
            left, right = self.value(node.left), self.value(node.right)
            if isinstance(node.op, ast.Pow):
                return self._call("pow", [left, right])
            op = {ast.Add: b.fadd, ast.Sub: b.fsub, ast.Mult: b.fmul, ast.Div: b.fdiv}.get(type(node.op))
            if op is None:
                raise NotImplementedError(f"the operator {type(node.op).__name__}")
            return op(left, right, flags=f)
        if _call_name(node) and not node.keywords:
            name = _call_name(node)
            args = [self.value(a) for a in node.args]
            if name in _UNARY and len(args) == 1:
                return self._call(_UNARY[name], args)
            if name in ("max", "min") and len(args) == 2:  # Python's: the first unless the second is larger (smaller)
                beats = b.fcmp_ordered(">" if name == "max" else "<", args[1], args[0])
                return b.select(beats, args[1], args[0])
            raise NotImplementedError(f"the call {name}")
        if isinstance(node, ast.IfExp):
            test = node.test
            if not (isinstance(test, ast.Compare) and len(test.ops) == 1 and type(test.ops[0]) in _COMPARE):
                raise NotImplementedError(f"the condition on line {node.lineno}")
            # Both branches are evaluated (straight-line code); the one not taken is discarded.
            left, right = self.value(test.left), self.value(test.comparators[0])
            condition = b.fcmp_ordered(_COMPARE[type(test.ops[0])], left, right)
            return b.select(condition, self.value(node.body), self.value(node.orelse))
        raise NotImplementedError(f"the expression {type(node).__name__} on line {node.lineno}")

    def _bind(self, name: str, call: ast.Call) -> None:
        """``name = carray(pointers.as_pointer(name_at), shape)``: the array at an address argument."""
        pointer, shape = (call.args + [None, None])[:2]
        address = pointer.args[0].id if _call_name(pointer) == "pointers.as_pointer" and isinstance(
            pointer.args[0], ast.Name) else None
        if address != f"{name}_at" or address not in self.addresses or not isinstance(shape, ast.Tuple):
            raise NotImplementedError(f"the array binding on line {call.lineno}")
        self.arrays[name] = self.builder.inttoptr(self.addresses[address], self.double.as_pointer())
        if len(shape.elts) == 2:
            self.columns[name] = shape.elts[1].value

    def statement(self, node) -> bool:
        """Translate one statement; False for one that is not straight-line code."""
        if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant):
            return True  # a docstring
        if isinstance(node, ast.Pass):
            return True
        if not (isinstance(node, ast.Assign) and len(node.targets) == 1):
            return False
        target, value = node.targets[0], node.value
        if isinstance(target, ast.Name):
            if _call_name(value) == "carray":
                self._bind(target.id, value)
                return True
            self.values[target.id] = self.value(value)
            return True
        if isinstance(target, ast.Subscript):
            array, address = self._address(target)
            if array not in self.writes:
                raise NotImplementedError(f"writing {array}")
            self.builder.store(self.value(value), address)
            return True
        raise NotImplementedError(f"the statement on line {node.lineno}")


def translate(source: str, prefix: str) -> str:
    """The LLVM IR of a generated module's kernels, named ``{prefix}_{kernel}``."""
    import llvmlite.ir as ir

    tree = ast.parse(source)
    # Long sums print as deeply nested binary operations, and the translation recurses through them.
    sys.setrecursionlimit(max(sys.getrecursionlimit(), 50_000))
    functions = {f.name: f for f in tree.body if isinstance(f, ast.FunctionDef)}
    module = ir.Module(name=prefix)
    for kernel, source_name, fast, reads, writes in KERNELS:
        function = _Function(ir, module, f"{prefix}_{kernel}", fast, reads, writes, functions[source_name])
        for node in functions[source_name].body:
            if not function.statement(node):
                raise NotImplementedError(f"the statement on line {node.lineno}")
        function.builder.ret_void()
    return str(module)


def target_machine():
    import llvmlite.binding as llvm

    llvm.initialize_native_target()
    llvm.initialize_native_asmprinter()
    target = llvm.Target.from_default_triple()
    return target.create_target_machine(cpu=llvm.get_host_cpu_name(), features=llvm.get_host_cpu_features().flatten(),
                                        opt=3, reloc="pic", codemodel="jitdefault")


def machine_tag() -> str:
    """What the machine code depends on besides the source: LLVM's version and this CPU."""
    import llvmlite
    import llvmlite.binding as llvm

    text = "|".join([llvmlite.__version__, llvm.get_default_triple(), llvm.get_host_cpu_name(),
                     llvm.get_host_cpu_features().flatten()])
    return hashlib.sha256(text.encode()).hexdigest()[:8]


def compile_object(ir_text: str) -> bytes:
    """Optimise the IR (LLVM's -O2 pipeline) and return the machine code as an object file."""
    import llvmlite.binding as llvm

    machine = target_machine()
    module = llvm.parse_assembly(ir_text)
    module.verify()
    passes = llvm.create_pass_builder(machine, llvm.create_pipeline_tuning_options(speed_level=2))
    passes.getModulePassManager().run(module, passes)
    return machine.emit_object(module)


_OBJECTS: dict[str, object] = {}  # prefix -> the LLVM engine holding that module's machine code
_OBJECTS_GUARD = threading.Lock()


def machine_code(prefix: str, make_ir) -> object:
    """The LLVM engine holding the machine code of the IR module ``make_ir()`` (its symbols named
    ``{prefix}_...``): from the model cache, compiled when missing or damaged, loaded once per
    process. The one route for the models' kernels and the hand-built IR (``mechanics.ir_builder``)."""
    import llvmlite.binding as llvm

    with _OBJECTS_GUARD:
        if prefix in _OBJECTS:
            return _OBJECTS[prefix]
        path = cache.cache_dir() / f"{prefix}-{machine_tag()}.o"
        with cache.entry_lock(path):
            code = cache.read_checked(path)
            if code is None:
                code = compile_object(make_ir())
                cache.write_checked(path, code)
        engine = llvm.create_mcjit_compiler(llvm.parse_assembly(""), target_machine())
        engine.add_object_file(llvm.ObjectFileRef.from_data(code))
        engine.finalize_object()
        _OBJECTS[prefix] = engine
        return engine


def function_address(engine, name: str) -> int:
    """A function's address in an engine of :func:`machine_code`; missing is a damaged object."""
    address = engine.get_function_address(name)
    if not address:
        raise ImportError(f"{name} missing from its machine code")
    return address


_ENGINES: dict[str, tuple] = {}  # prefix -> its kernels (each holding the engine with their machine code)
_ENGINES_GUARD = threading.Lock()


def model_kernels(source: str) -> tuple:
    """The compiled kernels of a generated module's source, as ``pointers.Kernel`` objects in the order
    of ``pointers.SIGNATURES`` (:func:`machine_code`, compiled from ``source`` when missing)."""
    from backhand.mechanics.pointers import SIGNATURES, Kernel

    prefix = symbol_prefix(source)
    with _ENGINES_GUARD:
        if prefix not in _ENGINES:
            engine = machine_code(prefix, lambda: translate(source, prefix))
            _ENGINES[prefix] = tuple(Kernel(function_address(engine, f"{prefix}_{kernel}"), signature, engine)
                                     for (kernel, *_), signature in zip(KERNELS, SIGNATURES, strict=True))
        return _ENGINES[prefix]


def python_functions(source: str) -> dict:
    """A generated module's names and functions as plain Python on numpy arrays (``cfunc`` a
    no-op, ``carray(pointers.as_pointer(a), shape)`` the array ``a`` reshaped): the source's own meaning,
    to check a compiled kernel against, without compiling anything."""
    import math

    body = "\n".join(line for line in source.splitlines() if not line.startswith(("from ", "import ")))
    from types import SimpleNamespace

    names = {"math": math, "cfunc": lambda *a, **k: (lambda f: f), "carray": lambda a, shape: a.reshape(shape),
             "pointers": SimpleNamespace(as_pointer=lambda a: a, TERMS=None, EVENTS=None, OUTPUTS=None)}
    exec(compile(body, "generated model", "exec"), names)
    return names


# A model of one coordinate that does nothing: what the integrator is compiled with.
NULL_MODEL = """\
N_COORDINATES = 1


def model_terms(t, y_at, p_at, x_at, mass_at, accel_at):
    mass = carray(pointers.as_pointer(mass_at), (1, 1))
    accel = carray(pointers.as_pointer(accel_at), (1,))
    mass[0, 0] = 1.0
    accel[0] = 0.0


def model_events(t, y_at, p_at, x_at, g_at):
    pass


def model_outputs(t, y_at, p_at, x_at, ydot_at, out_at):
    pass
"""
