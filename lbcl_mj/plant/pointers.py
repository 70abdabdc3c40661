"""Raw memory and MuJoCo's C functions from numba-compiled code.

Compiled code reaches an ``MjData``'s arrays by their addresses (``arr.ctypes.data``; the
arrays live as long as the ``MjData``) and calls MuJoCo's C API (``mj_step``, ``mj_forward``)
through its function address in the shared library the ``mujoco`` package ships. Addresses
are passed as int64 arguments, never compiled in, so the functions using them can be cached.
"""

from __future__ import annotations

import ctypes
import glob
import os

import mujoco

try:
    from llvmlite import ir
    from numba import types
    from numba.core import cgutils
    from numba.extending import intrinsic
except ImportError:  # pragma: no cover - exercised only where numba is absent
    intrinsic = None

_LIB: ctypes.CDLL | None = None


def mujoco_function(name: str) -> int:
    """Address of a C function of the MuJoCo library the bindings use (0 if not found)."""
    global _LIB
    if _LIB is None:
        here = os.path.dirname(mujoco.__file__)
        found = sorted(glob.glob(os.path.join(here, "libmujoco*"))) + sorted(
            glob.glob(os.path.join(here, "mujoco*.dll"))
        )
        if not found:
            return 0
        _LIB = ctypes.CDLL(found[0])
    fn = getattr(_LIB, name, None)
    return 0 if fn is None else ctypes.cast(fn, ctypes.c_void_p).value or 0


if intrinsic is not None:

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
    def i32_at(typingctx, addr):
        """An int32 pointer from an int64 address."""

        def codegen(context, builder, sig, args):
            return builder.inttoptr(args[0], ir.PointerType(ir.IntType(32)))

        return types.CPointer(types.int32)(types.int64), codegen

    @intrinsic
    def address(typingctx, ptr):
        """The int64 address of a void pointer."""

        def codegen(context, builder, sig, args):
            return builder.ptrtoint(args[0], ir.IntType(64))

        return types.int64(types.voidptr), codegen

    @intrinsic
    def call_mj(typingctx, fn, m, d):
        """Call ``void fn(const mjModel* m, mjData* d)`` given the three addresses."""

        def codegen(context, builder, sig, args):
            fnty = ir.FunctionType(ir.VoidType(), [cgutils.voidptr_t, cgutils.voidptr_t])
            fptr = builder.inttoptr(args[0], fnty.as_pointer())
            mp = builder.inttoptr(args[1], cgutils.voidptr_t)
            dp = builder.inttoptr(args[2], cgutils.voidptr_t)
            builder.call(fptr, [mp, dp])
            return context.get_dummy_value()

        return types.void(types.int64, types.int64, types.int64), codegen
