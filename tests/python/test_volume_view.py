"""ibatm.Volume over a numpy array's own memory (no copy) where that is safe, else a copy.

The samplers read up to 16 bytes past the last voxel: a view needs them readable, in
the page of the last byte or inside a buffer around the array."""
import gc
import mmap
import weakref

import numpy as np
import pytest

import ibatm
from conftest import random_volume, same_bits, small_config

DTYPES = ["uint8", "uint16", "int16", "float32", "float64"]
SHAPE = (20, 18, 16)
CONFIG = small_config(compositing={"mode": "ibatm", "weights": {"max_intensity": 1, "max_gradient": 1}})
SLACK = 16


def render(volume, config=CONFIG):
    return ibatm.render(config, volume=volume).hdr


def inside_bigger_buffer(data):
    """`data` as the C-contiguous front of a larger array: the rest covers the slack."""
    buf = np.zeros(data.size + 64, data.dtype)
    buf[:data.size] = data.ravel()
    view = buf[:data.size].reshape(data.shape)
    assert not view.flags.owndata
    return view


def at_page_end(data, gap):
    """`data` copied into an anonymous mmap so that it ends `gap` bytes before the map's end
    (a page end); returns (array, map)."""
    nbytes = data.nbytes
    size = (nbytes + gap + mmap.PAGESIZE - 1) // mmap.PAGESIZE * mmap.PAGESIZE
    mm = mmap.mmap(-1, size)
    array = np.frombuffer(mm, data.dtype, count=data.size, offset=size - gap - nbytes).reshape(data.shape)
    array[...] = data
    return array, mm


@pytest.mark.parametrize("dtype", DTYPES)
def test_a_contiguous_array_is_viewed_and_renders_the_copys_bits(dtype):
    data = inside_bigger_buffer(random_volume(dtype, SHAPE))
    vol = ibatm.Volume(data)
    copied = ibatm.Volume(data, copy=True)
    assert vol.is_view and not copied.is_view
    assert "(view)" in vol.source and "(view)" not in copied.source
    assert vol.data_range == copied.data_range and vol.window == copied.window
    assert same_bits(render(vol), render(copied))


def test_an_array_that_owns_its_memory_is_viewed_when_the_slack_is_in_its_last_page():
    for seed in range(8):
        data = random_volume("uint8", (3, 5, 7 + seed), seed=seed)  # odd sizes: ends anywhere in a page
        end = data.ctypes.data + data.nbytes
        slack_in_page = (end - 1) // mmap.PAGESIZE == (end - 1 + SLACK) // mmap.PAGESIZE
        assert ibatm.Volume(data).is_view == slack_in_page


def test_layouts_that_are_viewed():
    data = random_volume("float32", SHAPE)
    reference = render(ibatm.Volume(data, copy=True))
    big = inside_bigger_buffer(random_volume("float32", (SHAPE[0] + 5,) + SHAPE[1:]))
    big[2:2 + SHAPE[0]] = data
    mapped, mm = at_page_end(data, SLACK)
    cases = {
        "z slices of a bigger array": (big[2:2 + SHAPE[0]], "zyx"),
        "[x, y, z] in Fortran order": (np.asfortranarray(data.transpose(2, 1, 0)), "xyz"),
        "mmap, 16 bytes before the page end": (mapped, "zyx"),
        "reversed twice": (inside_bigger_buffer(data)[::-1, ::-1, ::-1][::-1, ::-1, ::-1], "zyx"),
    }
    for name, (array, axes) in cases.items():
        vol = ibatm.Volume(array, axes=axes, copy=False)
        assert vol.is_view, name
        assert same_bits(render(vol), reference), name
    assert len(mm) % mmap.PAGESIZE == 0


def test_an_array_ending_at_a_page_end_is_viewed_only_inside_a_bigger_buffer():
    data = random_volume("uint16", SHAPE)
    reference = render(ibatm.Volume(data, copy=True))
    alone, mm = at_page_end(data, 0)
    vol = ibatm.Volume(alone)
    assert not vol.is_view
    assert same_bits(render(vol), reference)
    with pytest.raises(ibatm.ValueError, match="page"):
        ibatm.Volume(alone, copy=False)
    # The same page end in the middle of a map: the next page holds the slack.
    big = mmap.mmap(-1, len(mm) + mmap.PAGESIZE)
    inner = np.frombuffer(big, data.dtype, count=data.size, offset=len(mm) - data.nbytes).reshape(SHAPE)
    inner[...] = data
    assert (inner.ctypes.data + inner.nbytes) % mmap.PAGESIZE == 0
    vol = ibatm.Volume(inner, copy=False)
    assert vol.is_view and same_bits(render(vol), reference)


def test_a_memory_mapped_file_is_viewed(tmp_path):
    data = random_volume("int16", SHAPE)
    path = tmp_path / "v.raw"
    data.tofile(path)
    mapped = np.memmap(path, dtype=np.int16, mode="r", shape=SHAPE)
    vol = ibatm.Volume(mapped)
    assert vol.is_view == ((mapped.ctypes.data + mapped.nbytes - 1) // mmap.PAGESIZE ==
                           (mapped.ctypes.data + mapped.nbytes - 1 + SLACK) // mmap.PAGESIZE)
    assert same_bits(render(vol), render(ibatm.Volume(data, copy=True)))


@pytest.mark.parametrize("dtype", DTYPES)
def test_layouts_that_are_copied(dtype):
    data = random_volume(dtype, SHAPE)
    reference = render(ibatm.Volume(data, copy=True))
    bigger = np.zeros((40, 18, 33), dtype=dtype)
    bigger[::2, :, 1::2] = data
    raw = bytearray(data.nbytes + 64)
    misaligned = np.frombuffer(raw, dtype, count=data.size, offset=1).reshape(SHAPE)
    misaligned[...] = data
    cases = {
        "strided": (bigger[::2, :, 1::2], "contiguous"),
        "[z, y, x] in Fortran order": (np.asfortranarray(data), "contiguous"),
        "reversed": (np.ascontiguousarray(data[::-1])[::-1], "contiguous"),
        "swapped bytes": (inside_bigger_buffer(data).astype(data.dtype.newbyteorder("S")), "byte order"),
        "misaligned": (misaligned, "aligned"),
    }
    if dtype == "uint8":
        del cases["misaligned"], cases["swapped bytes"]  # one byte: always aligned, no byte order
    for name, (array, why) in cases.items():
        vol = ibatm.Volume(array)
        assert not vol.is_view, name
        assert same_bits(render(vol), reference), (dtype, name)
        with pytest.raises(ibatm.ValueError, match=why):
            ibatm.Volume(array, copy=False)


def test_a_view_keeps_the_array_alive():
    data = inside_bigger_buffer(random_volume("float32", SHAPE))
    expected = render(ibatm.Volume(data, copy=True))
    vol = ibatm.Volume(data)
    assert vol.is_view
    owner = weakref.ref(data.base)
    del data
    gc.collect()
    assert owner() is not None
    np.zeros(10 ** 6)  # reuse freed memory, were it freed
    assert same_bits(render(vol), expected)
    del vol
    gc.collect()
    assert owner() is None


def test_a_view_sees_writes_to_the_array_a_copy_does_not():
    # No derived state to go stale: a fixed window, no gradients, no empty-space skipping.
    config = small_config(compositing={"mode": "dvr"}, sampling={"skipping": False})
    data = inside_bigger_buffer(random_volume("float32", SHAPE))
    window = (float(data.min()), float(data.max()))
    view, copied = ibatm.Volume(data, window=window), ibatm.Volume(data, window=window, copy=True)
    before = render(view, config)
    data[:, :, : SHAPE[2] // 2] = window[0]
    after = render(view, config)
    assert not same_bits(after, before)
    assert same_bits(after, render(ibatm.Volume(data.copy(), window=window), config))
    assert same_bits(render(copied, config), before)


def test_views_render_from_threads_after_the_array_is_dropped():
    from concurrent.futures import ThreadPoolExecutor
    data = inside_bigger_buffer(random_volume("uint16", SHAPE))
    expected = render(ibatm.Volume(data, copy=True))
    vol = ibatm.Volume(data)
    del data
    with ThreadPoolExecutor(4) as pool:
        images = list(pool.map(lambda _: render(vol), range(8)))
    assert all(same_bits(img, expected) for img in images)
    del vol, images  # the last reference may go from this thread: the array is released with the GIL
    gc.collect()


def test_a_refused_view_does_not_keep_the_array():
    data = inside_bigger_buffer(random_volume("float32", SHAPE))
    owner = weakref.ref(data.base)
    with pytest.raises(ibatm.ValueError, match="window"):
        ibatm.Volume(data, window=(2, 1))  # refused after the view was made
    del data
    gc.collect()
    assert owner() is None
