"""ibatm.Volume from numpy arrays of every voxel type and memory order, and from files."""
import numpy as np
import pytest

import ibatm
from conftest import random_volume, same_bits, small_config, write_raw

DTYPES = ["uint8", "uint16", "int16", "float32", "float64"]
CONFIG = small_config(compositing={"mode": "ibatm", "weights": {"max_intensity": 1, "max_gradient": 1}})


def render(volume):
    return ibatm.render(CONFIG, volume=volume).hdr


@pytest.mark.parametrize("dtype", DTYPES)
def test_every_voxel_type_renders_as_its_raw_file(tmp_path, dtype):
    data = random_volume(dtype)
    vol = ibatm.Volume(data)
    assert vol.dims == (16, 18, 20) and vol.dtype == dtype
    assert vol.data_range == (float(data.min()), float(data.max()))
    from_file = ibatm.Volume.load(**write_raw(tmp_path / "v.raw", data))
    assert vol.window == from_file.window
    assert same_bits(render(vol), render(from_file))


@pytest.mark.parametrize("dtype", DTYPES)
def test_memory_order_and_byte_order_do_not_change_the_image(dtype):
    data = random_volume(dtype)
    reference = render(ibatm.Volume(data))
    bigger = np.zeros((40, 18, 33), dtype=dtype)
    bigger[::2, :, 1::2] = data
    layouts = {
        "fortran": np.asfortranarray(data),
        "strided": bigger[::2, :, 1::2],
        "reversed": data[::-1, ::-1, ::-1][::-1, ::-1, ::-1],
        "swapped": data.astype(data.dtype.newbyteorder("S")),
        "xyz": ibatm.Volume(np.ascontiguousarray(data.transpose(2, 1, 0)), axes="xyz"),
        "xyz_fortran": ibatm.Volume(data.transpose(2, 1, 0), axes="xyz"),  # no copy needed for the layout
    }
    assert not layouts["strided"].flags.c_contiguous and layouts["fortran"].flags.f_contiguous
    for name, layout in layouts.items():
        vol = layout if isinstance(layout, ibatm.Volume) else ibatm.Volume(layout)
        assert vol.dims == (16, 18, 20), name
        assert same_bits(render(vol), reference), (dtype, name)


def test_spacing_origin_and_window():
    data = random_volume("uint16")
    vol = ibatm.Volume(data, spacing=(1, 2, 0.5), origin=(3, 0, 0), window=(100, 30000))
    assert vol.spacing == (1, 2, 0.5) and vol.origin == (3, 0, 0) and vol.window == (100, 30000)
    assert not same_bits(render(vol), render(ibatm.Volume(data)))


def test_non_finite_voxels_are_counted_and_render():
    data = random_volume("float64")
    data[3, 4, 5] = np.nan
    data[4, 4, 5] = np.inf
    vol = ibatm.Volume(data)
    assert vol.non_finite == 2
    assert np.isfinite(render(vol)).all()


def test_bad_arrays_are_refused():
    with pytest.raises(ibatm.ValueError, match="3-d array"):
        ibatm.Volume(np.zeros((4, 4), np.uint8))
    with pytest.raises(ibatm.ValueError, match="uint8, uint16, int16, float32, float64"):
        ibatm.Volume(np.zeros((4, 4, 4), np.int32))
    with pytest.raises(ibatm.ValueError, match="at least one voxel"):
        ibatm.Volume(np.zeros((0, 4, 4), np.uint8))
    with pytest.raises(ibatm.ValueError, match="window"):
        ibatm.Volume(np.zeros((4, 4, 4), np.uint8), window=(2, 1))
    with pytest.raises(ibatm.ValueError, match="spacing"):
        ibatm.Volume(np.zeros((4, 4, 4), np.uint8), spacing=(1, 0, 1))
    with pytest.raises(ibatm.UsageError, match="axes"):
        ibatm.Volume(np.zeros((4, 4, 4), np.uint8), axes="yxz")


def test_load_nrrd_vdb_and_generators(tmp_path):
    data = random_volume("uint8")
    nz, ny, nx = data.shape
    data.tofile(tmp_path / "v.raw")
    with open(tmp_path / "v.nhdr", "w") as f:
        f.write("NRRD0004\ntype: uint8\ndimension: 3\nsizes: %d %d %d\nencoding: raw\ndata file: v.raw\n"
                % (nx, ny, nz))
    nrrd = ibatm.Volume.load(tmp_path / "v.nhdr")
    assert nrrd.dims == (nx, ny, nz)
    assert same_bits(render(nrrd), render(ibatm.Volume(data)))
    gen = ibatm.Volume.load(generator="marschner_lobb", size=24)
    assert gen.dims == (24, 24, 24) and gen.dtype == "float32"
    config_volume = ibatm.Volume.from_config({"volume": {"generator": "shepp_logan", "size": 48}})
    assert same_bits(render(config_volume), ibatm.render(CONFIG).hdr)


def test_load_errors_name_the_key():
    with pytest.raises(ibatm.ConfigError) as e:
        ibatm.Volume.load(generator="shepp_logan", size=16, dimz=3)
    assert e.value.key == "volume.dimz"
    with pytest.raises(ibatm.IoError) as e:
        ibatm.Volume.load("no/such/file.nrrd")
    assert e.value.path.endswith("no/such/file.nrrd") and e.value.exit_code == 4


def test_load_a_vdb_file_from_the_data_root():
    try:
        vol = ibatm.Volume.load("data:smoke_arnold_usd_test0030.vdb")
    except ibatm.ConfigError as e:
        pytest.skip("no data root here: %s" % e)
    assert vol.dtype is None and "grid" in vol.source
    img = ibatm.render(small_config(), volume=vol, camera__width=24, camera__height=24).hdr
    assert img.shape == (24, 24, 4) and img[..., 3].max() > 0
