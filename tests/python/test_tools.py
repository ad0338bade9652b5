"""measures, compare, run, render_batch and image files, against the command line."""
import json
import os

import numpy as np
import pytest

import ibatm
from conftest import render_cli, run_cli, same_bits, small_config, write_yaml


def test_measures_are_the_command_lines():
    lines = run_cli(["measures"]).stdout.splitlines()[1:]
    cli = {line.split()[0] for line in lines if line.strip()}
    builtin = {m["name"] for m in ibatm.measures() if m["origin"] == "built-in"}
    assert builtin == cli and "max_intensity" in builtin


def test_compare_equals_the_command_line(tmp_path, shepp):
    path = write_yaml(tmp_path / "c.yaml", small_config(camera={"type": "orbit", "width": 180, "height": 170}))
    a_hdr, a_png, _ = render_cli(tmp_path, path, ["compositing.mode=dvr"], name="a")
    b_hdr, b_png, _ = render_cli(tmp_path, path, [], name="b")
    for ext in (".exr", ".png"):
        cli = json.loads(run_cli(["compare", tmp_path / ("a" + ext), tmp_path / ("b" + ext), "--json"]).stdout)
        from_files = ibatm.compare(tmp_path / ("a" + ext), str(tmp_path / ("b" + ext)))
        arrays = (a_hdr, b_hdr) if ext == ".exr" else (a_png, b_png)
        from_arrays = ibatm.compare(*arrays)
        for key, value in cli.items():
            assert from_files[key] == pytest.approx(value, rel=1e-12, abs=1e-15), (ext, key)
            assert from_arrays[key] == from_files[key], (ext, key)
        assert from_files["flip_error_map"].shape == (170, 180, 1)
    same = ibatm.compare(a_hdr, a_hdr)
    assert same["psnr"] == float("inf") and same["mse"] == 0
    with pytest.raises(ibatm.ValueError, match="size"):
        ibatm.compare(a_hdr, a_hdr[:100])


def test_render_batch_equals_separate_renders(shepp):
    weights = [{"max_intensity": w} for w in (0, 0.5, 1)] + [{"max_gradient": 2, "max_intensity": 0.5}]
    config = small_config()
    for skipping in (True, False):
        batch = ibatm.render_batch(config, weights, volume=shepp, sampling__skipping=skipping)
        assert len(batch) == len(weights)
        for w, r in zip(weights, batch):
            single = ibatm.render(config, volume=shepp, sampling__skipping=skipping,
                                  overrides={"compositing.weights": w})
            assert r.config["compositing"]["weights"] == single.config["compositing"]["weights"]
            if skipping:
                assert np.abs(r.hdr - single.hdr).max() <= 1e-6
            else:
                assert same_bits(r.hdr, single.hdr)
    assert ibatm.render_batch(config, [], volume=shepp) == []


def test_run_writes_the_experiment(tmp_path):
    experiment = {
        "experiment": "pytest_run",
        "base": small_config(camera={"type": "orbit", "width": 24, "height": 24}),
        "variants": {"A": {"set": {"compositing.mode": "dvr"}}, "B": {"set": {"compositing.mode": "mip"}}},
        "reference": "A",
        "metrics": ["ssim"],
    }
    path = write_yaml(tmp_path / "exp.yaml", experiment)
    summary = ibatm.run(path, out_root=tmp_path / "out", plots=False, camera__width=20)
    assert summary["rendered"] == 2 and summary["failed"] == 0
    out = summary["out_dir"]
    assert os.path.isfile(os.path.join(out, "metrics.csv"))
    b = ibatm.read_image(os.path.join(out, "B", "out.exr"))
    mip = ibatm.render(experiment["base"], compositing__mode="mip", camera__width=20).hdr
    assert same_bits(b, mip)
    again = ibatm.run(path, out_root=str(tmp_path / "out"), plots=False, camera__width=20)
    assert again["skipped"] == 2 and again["rendered"] == 0
    with pytest.raises(ibatm.IoError):
        ibatm.run(tmp_path / "missing.yaml")


def test_images_round_trip(tmp_path):
    rng = np.random.default_rng(3)
    hdr = rng.random((9, 7, 4), dtype=np.float32) * 3
    ibatm.write_image(str(tmp_path / "a.exr"), hdr)
    assert same_bits(ibatm.read_image(str(tmp_path / "a.exr")), hdr)
    display = (rng.random((9, 7, 3)) * 255).astype(np.uint8)
    ibatm.write_image(str(tmp_path / "a.png"), display)
    assert np.array_equal(np.round(ibatm.read_image(str(tmp_path / "a.png")) * 255).astype(np.uint8), display)
    with pytest.raises(ibatm.IoError):
        ibatm.read_image(str(tmp_path / "none.exr"))
