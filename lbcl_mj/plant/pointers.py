"""Raw addresses inside the native passive-force callback (plant/native_force.py).

MuJoCo calls the callback with ``mjModel*`` and ``mjData*`` only; the callback finds the
arrays of a registered ``MjData`` (``qpos``, ``qvel``, ``qfrc_passive``: ``arr.ctypes.data``,
valid as long as the ``MjData`` lives) in a table of int64 addresses. These intrinsics turn an
address into a typed pointer for ``numba.carray``, and a pointer back into an address. Nothing
else in the project uses raw memory or calls MuJoCo by address.
"""

from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.extending import intrinsic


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
