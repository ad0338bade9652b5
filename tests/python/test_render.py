"""ibatm.render gives the command line's bits; configs, overrides, stats; a Volume
reused from several threads; the GIL released while rendering."""
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import ibatm
from conftest import render_cli, same_bits, small_config, write_yaml, random_volume, write_raw

# Each case is a set of overrides on the small config; together they cover the modes,
# two measures mixed, shading, thresholds and the float64 reference path.
CASES = {
    "dvr": {"compositing.mode": "dvr"},
    "ibatm_mi_mg": {"compositing.weights": {"max_intensity": 0.5, "max_gradient": 2}},
    "mip": {"compositing.mode": "mip"},
    "mida": {"compositing.mode": "mida", "compositing.gamma": -0.3},
    "shaded": {"shading.enabled": True, "transfer_function.thresholds.gradient": [0.05, 1]},
    "perspective": {"camera.projection": "perspective", "camera.zoom": 1.5},
    "double": {"sampling.precision": "double", "compositing.mode": "ibatm"},
}


def yaml_value(v):
    import json
    return json.dumps(v)


@pytest.mark.parametrize("case", sorted(CASES))
def test_bits_equal_the_command_line(tmp_path, shepp, case):
    config = write_yaml(tmp_path / "c.yaml", small_config())
    sets = ["%s=%s" % (k, yaml_value(v)) for k, v in CASES[case].items()]
    hdr, display, stats = render_cli(tmp_path, config, sets)
    for volume in (None, shepp):  # the config's volume, and a Volume loaded beforehand
        r = ibatm.render(config, volume=volume, overrides=CASES[case])
        assert r.hdr.dtype == np.float32 and r.hdr.shape == (32, 40, 4)
        assert same_bits(r.hdr, hdr), case
        assert r.display.dtype == np.uint8 and np.array_equal(r.display, display), case
        assert set(r.stats) == set(stats)
        assert r.stats["samples_evaluated"] == stats["samples_evaluated"]


def test_bits_equal_the_command_line_for_a_numpy_volume(tmp_path):
    data = random_volume(np.int16)
    config = small_config(volume=write_raw(tmp_path / "v.raw", data))
    path = write_yaml(tmp_path / "c.yaml", config)
    hdr, display, _ = render_cli(tmp_path, path, ["compositing.weights={max_gradient: 1, max_intensity: 1}"])
    r = ibatm.render(config, volume=ibatm.Volume(data),
                     overrides={"compositing.weights": {"max_gradient": 1, "max_intensity": 1}})
    assert same_bits(r.hdr, hdr) and np.array_equal(r.display, display)


def test_a_path_yaml_text_and_a_dict_are_the_same_config(tmp_path, shepp):
    config = small_config()
    path = write_yaml(tmp_path / "c.yaml", config)
    with open(path) as f:
        text = f.read()
    images = [ibatm.render(c, volume=shepp).hdr for c in (config, path, text, tmp_path / "c.yaml")]
    for img in images[1:]:
        assert same_bits(img, images[0])


def test_keyword_overrides_equal_the_overrides_dict_and_the_config(shepp):
    a = ibatm.render(small_config(), volume=shepp, compositing__mode="mip", camera__width=24).hdr
    b = ibatm.render(small_config(), volume=shepp, overrides={"compositing.mode": "mip", "camera.width": 24}).hdr
    config = small_config()
    config["compositing"] = {"mode": "mip"}
    config["camera"]["width"] = 24
    c = ibatm.render(config, volume=shepp).hdr
    assert a.shape == (32, 24, 4)
    assert same_bits(a, b) and same_bits(a, c)
    dvr = ibatm.render(small_config(), volume=shepp, compositing__mode="dvr", camera__width=24).hdr
    assert not same_bits(a, dvr)  # the override did something


def test_the_resolved_config_and_stats():
    r = ibatm.render(small_config(), camera__width=16)
    assert r.config["camera"]["width"] == 16
    assert r.config["sampling"]["step"] == 1.0
    assert "volume" not in r.config
    assert r.stats["width"] == 16 and r.stats["height"] == 32
    assert r.stats["render_ms"] > 0 and r.stats["load_ms"] > 0
    assert 0 < r.stats["samples_evaluated"] <= r.stats["samples_nominal"]


def test_a_volume_replaces_the_configs_volume_section(tmp_path):
    data = random_volume(np.uint8)
    config = small_config(volume={"generator": "sphere", "size": 8})
    r = ibatm.render(config, volume=ibatm.Volume(data))
    ref = ibatm.render(small_config(volume=write_raw(tmp_path / "v.raw", data)))
    assert same_bits(r.hdr, ref.hdr)


def test_a_volume_keeps_its_precomputation(shepp):
    assert not shepp.has_gradients
    first = ibatm.render(small_config(), volume=shepp, compositing__weights__max_gradient=1)
    assert shepp.has_gradients and first.stats["gradient_ms"] > 0
    again = ibatm.render(small_config(), volume=shepp, compositing__weights__max_gradient=1)
    assert again.stats["gradient_ms"] == 0 and again.stats["skip_grid_ms"] == 0
    assert same_bits(first.hdr, again.hdr)


def test_a_volume_shared_by_threads_gives_the_sequential_bits(shepp):
    variants = [{"compositing.mode": m} for m in ("dvr", "mip", "mida", "ibatm")] + [
        {"compositing.weights": {"max_gradient": 1.5}}, {"compositing.weights": {"local_variance": 4}},
        {"shading.enabled": True}, {"camera.azimuth": 100}]
    fresh = ibatm.Volume.load(generator="shepp_logan", size=48)
    with ThreadPoolExecutor(max_workers=4) as pool:  # first: they race to prepare the volume
        parallel = list(pool.map(lambda v: ibatm.render(small_config(), volume=fresh, overrides=v, threads=1).hdr,
                                 variants * 2))
    sequential = [ibatm.render(small_config(), volume=shepp, overrides=v).hdr for v in variants]
    for i, img in enumerate(parallel):
        assert same_bits(img, sequential[i % len(variants)]), variants[i % len(variants)]


def test_the_gil_is_released_while_rendering(shepp):
    done = threading.Event()
    ticks = []

    def work():
        ibatm.render(small_config(), volume=shepp, sampling__precision="double", camera__width=160,
                     camera__height=160, threads=1)
        done.set()

    t = threading.Thread(target=work)
    t.start()
    while not done.is_set():  # runs only while the render does not hold the GIL
        ticks.append(time.perf_counter())
        time.sleep(0.001)
    t.join()
    assert len(ticks) >= 10


def test_the_images_are_the_renders_buffers_not_copies(shepp):
    r = ibatm.render(small_config(), volume=shepp)
    assert type(r.hdr.base).__name__ == "PyCapsule" and not r.hdr.flags.owndata
    assert r.hdr.flags.c_contiguous and r.hdr.flags.writeable
    copy = np.array(r.hdr)
    assert (r.display == ibatm.tonemap(copy)).all()  # from the render's Image = from a copy
    assert r.display.flags.owndata and r.display.dtype == np.uint8 and r.display.shape == (32, 40, 3)
    # tonemap reads the array's memory, which is the Image's: a change shows.
    r.hdr[:, :20] = 0
    assert (ibatm.tonemap(r.hdr)[:, :20] == 0).all() and (ibatm.tonemap(r.hdr) == ibatm.tonemap(np.array(r.hdr))).all()
    assert (ibatm.tonemap(r.hdr[:, 20:]) == r.display[:, 20:]).all()  # a part of it: converted
    again = ibatm.render(small_config(), volume=shepp)
    assert again.config is again.config and again.config == r.config  # converted once, on first use


def test_the_finiteness_check_equals_numpys_on_random_bit_patterns():
    rng = np.random.default_rng(7)
    for n in (1, 7, 64, 1000, 4099):
        bits = rng.integers(0, 2 ** 32, n, dtype=np.uint64).astype(np.uint32)
        values = bits.view(np.float32)  # every class: NaNs, infinities, denormals, zeros
        assert ibatm._ibatm._all_finite(values) == bool(np.isfinite(values).all())
        finite = np.where(np.isfinite(values), values, np.float32(1e30))
        assert ibatm._ibatm._all_finite(finite)
        for special in (np.inf, -np.inf, np.nan):
            one = finite.copy()
            one[rng.integers(n)] = special
            assert not ibatm._ibatm._all_finite(one)
