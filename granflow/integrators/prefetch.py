"""``prefetch(arr, i)``: ask the CPU to start loading the cache line of ``arr[i]``.

A numba intrinsic emitting LLVM's ``llvm.prefetch`` (read, keep in all cache levels)
for the address of the first element of ``arr[i]`` (row i of a 2D array). It changes
no value and never faults (a prefetch of any address is only a hint), so the loop
may issue it for data it will probably need: in a system much larger than the cache
the event loop waits on chains of dependent loads (a body, its cell, the cell's
members, their records), and starting the next event's loads one event early hides
most of that wait (``event_loop.py``, docs/performance.md).

Plain numba code inlined into (and cached with) each generated loop.
"""

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

_READ = 0
_KEEP_IN_ALL_LEVELS = 3
_DATA_CACHE = 1


@intrinsic
def prefetch(typingctx, arr, i):
    """Prefetch the cache line holding arr[i] (arr[i, 0] for a 2D array)."""
    if not isinstance(arr, types.Array) or not isinstance(i, types.Integer):
        return None

    def codegen(context, builder, sig, args):
        aryty = sig.args[0]
        ary = context.make_array(aryty)(context, builder, args[0])
        index = context.cast(builder, args[1], sig.args[1], types.intp)
        zero = context.get_constant(types.intp, 0)
        ptr = cgutils.get_item_pointer(context, builder, aryty, ary,
                                       [index] + [zero] * (aryty.ndim - 1),
                                       wraparound=False)
        byte_ptr = builder.bitcast(ptr, ir.IntType(8).as_pointer())
        i32 = ir.IntType(32)
        fnty = ir.FunctionType(ir.VoidType(), [byte_ptr.type, i32, i32, i32])
        # the overloaded name mangles the pointer type ("p0i8" with typed pointers, which
        # LLVM versions with opaque pointers upgrade on reading)
        fn = cgutils.get_or_insert_function(builder.module, fnty,
                                            "llvm.prefetch." + byte_ptr.type.intrinsic_name)
        builder.call(fn, [byte_ptr, i32(_READ), i32(_KEEP_IN_ALL_LEVELS), i32(_DATA_CACHE)])
        return context.get_dummy_value()

    return types.void(arr, i), codegen
