"""Raw addresses inside the native passive-force callback (plant/native_force.py).

MuJoCo calls the callback with ``mjModel*`` and ``mjData*`` only; the callback finds the
arrays of a registered ``MjData`` (``qpos``, ``qvel``, ``qfrc_passive``: ``arr.ctypes.data``,
valid as long as the ``MjData`` lives) in a table of int64 addresses. These intrinsics turn an
address into a typed pointer for ``numba.carray``, and a pointer back into an address; and
:func:`registered` reads an address the process registered under a name
(:func:`register_address`) — resolved when the compiled code is linked into the process, so
that code compiled in one process and cached runs in another. Nothing else in the project uses
raw memory or calls MuJoCo by address.
"""

from __future__ import annotations

import ctypes

import llvmlite.binding as llvm
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

_HELD: dict[str, ctypes.c_int64] = {}  # the registered addresses, kept alive


def register_address(name: str, value: int) -> None:
    """Make ``value`` (an address) what :func:`registered` reads under ``name`` in this
    process; call it before the compiled code that reads it is loaded."""
    cell = _HELD.setdefault(name, ctypes.c_int64(0))
    cell.value = value
    llvm.add_symbol(name, ctypes.addressof(cell))


def registered(name: str):
    """An intrinsic reading the int64 registered under ``name`` (:func:`register_address`)."""

    @intrinsic
    def read(typingctx):
        def codegen(context, builder, sig, args):
            module = builder.module
            try:
                cell = module.get_global(name)
            except KeyError:
                cell = ir.GlobalVariable(module, ir.IntType(64), name=name)
                cell.linkage = "external"
            return builder.load(cell)

        return types.int64(), codegen

    return read


@intrinsic
def f64_at(typingctx, addr):
    """A float64 pointer from an int64 address (for ``numba.carray``)."""

    def codegen(context, builder, sig, args):
        return builder.inttoptr(args[0], ir.PointerType(ir.DoubleType()))

    return types.CPointer(types.float64)(types.int64), codegen


@intrinsic
def i64_at(typingctx, addr):
    """An int64 pointer from an int64 address."""

    def codegen(context, builder, sig, args):
        return builder.inttoptr(args[0], ir.PointerType(ir.IntType(64)))

    return types.CPointer(types.int64)(types.int64), codegen


@intrinsic
def address(typingctx, ptr):
    """The int64 address of a void pointer."""

    def codegen(context, builder, sig, args):
        return builder.ptrtoint(args[0], ir.IntType(64))

    return types.int64(types.voidptr), codegen
