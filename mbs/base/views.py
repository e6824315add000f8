"""C-ordered views of part of a flat array, for the kernels, without numba's reshape.

``flat[start:start + n].reshape(shape)`` in a numba kernel calls a C helper of numba's at run
time (``numba_attempt_nocopy_reshape``) to find out whether the view can share the data;
about 14 ns a call, and a flexible body's kernels take ~27 such views of its packed
invariants per evaluation. :func:`flat_view` builds the same view directly: the data pointer
moved by ``start`` items, the shape given, C strides; nothing is checked at run time, so the
caller keeps ``start + prod(shape)`` within ``flat`` (the packed layouts guarantee it).
"""

from __future__ import annotations

from numba import types
from numba.core import cgutils
from numba.core.imputils import impl_ret_borrowed
from numba.extending import intrinsic
from numba.np.arrayobj import make_array, populate_array


@intrinsic
def flat_view(typingctx, flat, start, shape):
    """The C-ordered view of shape ``shape`` (a tuple of integers) of the C-contiguous 1-D
    array ``flat`` from item ``start`` on: ``flat[start:start + prod(shape)].reshape(shape)``
    without its run-time helper (in the kernels only)."""
    if not (isinstance(flat, types.Array) and flat.ndim == 1 and flat.layout == "C"
            and isinstance(start, types.Integer) and isinstance(shape, types.BaseTuple)
            and all(isinstance(t, types.Integer) for t in shape.types)):
        return None
    ndim = len(shape.types)
    view = types.Array(flat.dtype, ndim, "C", readonly=not flat.mutable)
    signature = view(flat, start, shape)

    def codegen(context, builder, sig, args):
        flat_value, start_value, shape_value = args
        source = make_array(sig.args[0])(context, builder, flat_value)
        out = make_array(view)(context, builder)
        itemsize = context.get_constant(types.intp,
                                        context.get_abi_sizeof(context.get_data_type(
                                            flat.dtype)))
        dims = [context.cast(builder, d, t, types.intp)
                for d, t in zip(cgutils.unpack_tuple(builder, shape_value, ndim), shape.types,
                                strict=True)]
        strides = [itemsize] * ndim
        for k in range(ndim - 2, -1, -1):
            strides[k] = builder.mul(strides[k + 1], dims[k + 1])
        offset = context.cast(builder, start_value, sig.args[1], types.intp)
        populate_array(out, data=builder.gep(source.data, [offset]),
                       shape=cgutils.pack_array(builder, dims),
                       strides=cgutils.pack_array(builder, strides), itemsize=itemsize,
                       meminfo=source.meminfo, parent=source.parent)
        return impl_ret_borrowed(context, builder, view, out._getvalue())

    return signature, codegen
