"""Shared helpers of the Python module's tests: the ibatm executable, small configs,
and volumes written as raw files for the command line."""
import json
import os
import subprocess

import numpy as np
import pytest

import ibatm

IBATM_EXE = os.environ.get("IBATM_EXE", "ibatm")
SOURCE_DIR = os.environ.get("IBATM_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))


def small_config(**sections):
    """A render config of a 48^3 Shepp-Logan head at 40 x 32 pixels, orbit camera."""
    config = {
        "volume": {"generator": "shepp_logan", "size": 48},
        "camera": {"type": "orbit", "azimuth": 30, "elevation": 20, "width": 40, "height": 32},
        "transfer_function": {"opacity_scale": 0.5},
        "compositing": {"mode": "ibatm", "weights": {"max_intensity": 1.0}},
    }
    for key, value in sections.items():
        config[key] = value
    return config


def random_volume(dtype, shape=(20, 18, 16), seed=1):
    """A smooth-ish random array of `dtype`, shape (z, y, x)."""
    rng = np.random.default_rng(seed)
    base = rng.random(shape)
    z, y, x = np.meshgrid(*[np.linspace(-1, 1, n) for n in shape], indexing="ij")
    field = np.exp(-3 * (x * x + y * y + z * z)) + 0.2 * base
    dt = np.dtype(dtype)
    if dt.kind == "f":
        return (field * 100 - 20).astype(dt)
    info = np.iinfo(dt)
    lo, hi = max(info.min, -3000), min(info.max, 60000)
    return (lo + field / field.max() * (hi - lo)).astype(dt)


def write_raw(path, array):
    """Writes a C-order (z, y, x) array as a little-endian raw file; returns its volume section."""
    a = np.ascontiguousarray(array, dtype=array.dtype.newbyteorder("<"))
    a.tofile(path)
    nz, ny, nx = array.shape
    return {"path": str(path), "dims": [nx, ny, nz], "type": array.dtype.name}


def write_yaml(path, config):
    """Writes a config dict as YAML (JSON is YAML: flow style throughout)."""
    with open(path, "w") as f:
        json.dump(config, f, indent=1)
    return str(path)


def run_cli(args, check=True):
    proc = subprocess.run([IBATM_EXE] + [str(a) for a in args], capture_output=True, text=True)
    if check and proc.returncode != 0:
        raise AssertionError("ibatm %s failed (%d): %s" % (" ".join(map(str, args)), proc.returncode, proc.stderr))
    return proc


def render_cli(tmp_path, config_path, sets=(), name="cli"):
    """`ibatm render CONFIG --set ...` into tmp_path; returns (hdr, display, stats)."""
    hdr, ldr, stats = (tmp_path / (name + ext) for ext in (".exr", ".png", ".json"))
    args = ["render", config_path, "--quiet", "--stats", stats, "--set", "output.hdr=%s" % hdr,
            "--set", "output.ldr=%s" % ldr]
    for s in sets:
        args += ["--set", s]
    run_cli(args)
    display = np.round(ibatm.read_image(str(ldr)) * 255).astype(np.uint8)
    with open(stats) as f:
        return ibatm.read_image(str(hdr)), display, json.load(f)


def same_bits(a, b):
    """True when two float arrays are equal bit for bit."""
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


@pytest.fixture
def shepp():
    """The small config's volume, loaded once per test."""
    return ibatm.Volume.load(generator="shepp_logan", size=48)
