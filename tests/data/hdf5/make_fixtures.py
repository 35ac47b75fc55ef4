#!/usr/bin/python3
# The HDF5 reader's fixtures, written by h5py 3.7 (Debian's python3-h5py, HDF5 1.10.8): an
# independent writer. Values v = x + 10y + 100z (+ 1000t), x fastest, arrays shaped (z, y, x).
# Run from this folder: /usr/bin/python3 make_fixtures.py
# chunk_claims_4gib.h5 is not made here: it is fuzz_hdf5's input that found the missing storage
# check (a mutation of chunked_gzip.h5 whose chunk index claims 4 GiB). Nor is
# crashes_libhdf5.h5: a fuzz_hdf5 input on which libhdf5 1.10.8 dereferences a null pointer
# while it lists the file's links (H5Lvisit, H5F__accum_read), the probe's test.
import h5py
import numpy as np


def field(shape, dtype):
    z, y, x = np.indices(shape[-3:])
    v = x + 10 * y + 100 * z
    if len(shape) == 4:
        v = v[None] + 1000 * np.arange(shape[0])[:, None, None, None]
    return v.astype(dtype)


with h5py.File("plain.h5", "w") as f:  # contiguous, placed by spacing and origin (x, y, z)
    d = f.create_dataset("volume", data=field((5, 4, 3), "<u2"))
    d.attrs["spacing"] = [0.5, 0.75, 2.0]
    d.attrs["origin"] = np.array([1, -2, 3], dtype="i4")
with h5py.File("chunked_gzip.h5", "w") as f:  # chunks overhanging every axis, shuffle + gzip
    f.create_dataset("group/sub/data", data=field((9, 10, 11), "<f4") * 0.25, chunks=(4, 3, 5),
                     compression="gzip", compression_opts=6, shuffle=True)
with h5py.File("fiji_bigendian.h5", "w") as f:  # Fiji's element_size_um (z, y, x, µm), big-endian
    d = f.create_dataset("exported", data=field((6, 7, 8), ">i2") - 300)
    d.attrs["element_size_um"] = np.array([2.0, 0.5, 0.25], dtype="f4")
with h5py.File("timeseries.h5", "w") as f:  # rank 4: (t, z, y, x), a chunk a step
    f.create_dataset("t", data=field((3, 4, 5, 6), "<f8"), chunks=(1, 4, 5, 6), compression="gzip")
with h5py.File("several.h5", "w") as f:  # two volumes, a 2D image, a group: none is the one
    f.create_dataset("a", data=field((2, 2, 2), "u1"))
    f.create_dataset("g/b", data=field((2, 3, 2), "u1"))
    f.create_dataset("image", data=np.zeros((4, 4), "u1"))
    d = f.create_dataset("bad_spacing", data=field((2, 2, 2), "u1"))
    d.attrs["spacing"] = [1.0, 2.0]
    d = f.create_dataset("negative_spacing", data=field((2, 2, 2), "u1"))
    d.attrs["spacing"] = [1.0, -2.0, 1.0]
    f.create_dataset("int64", data=field((2, 2, 2), "<i8"))
    f.create_dataset("compound", data=np.zeros((2, 2, 2), dtype=[("a", "f4"), ("b", "i4")]))
    f.create_dataset("lzf", data=field((4, 4, 4), "<u2"), chunks=(2, 2, 2), compression="lzf")
