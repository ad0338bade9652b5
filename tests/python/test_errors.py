"""Errors are Python exceptions with the command line's message, file, line and key."""
import pytest

import ibatm
from conftest import run_cli, small_config, write_yaml


def cli_message(args):
    proc = run_cli(args, check=False)
    assert proc.returncode != 0
    line = proc.stderr.strip().splitlines()[-1]
    assert line.startswith("ibatm: error: ")
    return proc.returncode, line[len("ibatm: error: "):]


def test_a_misspelt_key_in_a_file_is_the_cli_error(tmp_path):
    config = small_config()
    config["camera"]["widht"] = 64
    path = write_yaml(tmp_path / "bad.yaml", config)
    code, message = cli_message(["render", path])
    with pytest.raises(ibatm.ConfigError) as e:
        ibatm.render(path)
    assert str(e.value) == message and e.value.exit_code == code == 3
    assert e.value.file == path and e.value.line > 1 and e.value.column > 0
    assert e.value.key == "camera.widht" and "width" in e.value.detail  # the suggestion


def test_a_bad_override_is_the_cli_error(tmp_path):
    path = write_yaml(tmp_path / "c.yaml", small_config())
    code, message = cli_message(["render", path, "--set", "compositing.mode=dvrr"])
    with pytest.raises(ibatm.ConfigError) as e:
        ibatm.render(path, compositing__mode="dvrr")
    assert str(e.value) == message and e.value.file == "--set compositing.mode" and e.value.key == "compositing.mode"
    with pytest.raises(ibatm.ConfigError) as e2:
        ibatm.render(path, overrides={"compositing.mode": "dvrr"})
    assert str(e2.value) == message


def test_an_unknown_measure_names_the_registered_ones():
    with pytest.raises(ibatm.ConfigError) as e:
        ibatm.render(small_config(), compositing__weights={"max_intensty": 1})
    assert e.value.key == "compositing.weights.max_intensty"
    assert 'did you mean "max_intensity"' in str(e.value) and "max_gradient" in str(e.value)


def test_a_dict_config_names_no_line():
    with pytest.raises(ibatm.ConfigError) as e:
        ibatm.render(small_config(sampling={"step": -1}))
    assert e.value.file == "<dict>" and e.value.line == 0 and e.value.key == "sampling.step"
    assert str(e.value).startswith("<dict>: sampling.step: ")


def test_yaml_text_names_its_line():
    with pytest.raises(ibatm.ConfigError) as e:
        ibatm.render("volume: {generator: sphere, size: 8}\ncamera:\n  zoom: -2\n")
    assert (e.value.file, e.value.line, e.value.key) == ("<string>", 3, "camera.zoom")
    with pytest.raises(ibatm.ConfigError) as e:
        ibatm.render("volume: [unclosed\n")
    assert "YAML syntax error" in str(e.value)


def test_missing_files_are_io_errors(tmp_path):
    missing = str(tmp_path / "missing.yaml")
    code, message = cli_message(["render", missing])
    with pytest.raises(ibatm.IoError) as e:
        ibatm.render(missing)
    assert str(e.value) == message and e.value.path == missing and e.value.exit_code == code
    assert isinstance(e.value, OSError) and isinstance(e.value, ibatm.Error)
    config = small_config(volume={"path": str(tmp_path / "v.raw"), "dims": [4, 4, 4], "type": "uint8"})
    with pytest.raises(ibatm.IoError):
        ibatm.render(config)


def test_a_missing_volume_and_malformed_overrides():
    with pytest.raises(ibatm.ConfigError, match="volume: is required"):
        ibatm.render({"camera": {"width": 8}})
    with pytest.raises(ibatm.UsageError, match="malformed key"):
        ibatm.render(small_config(), overrides={"camera..width": 8})
    with pytest.raises(ibatm.UsageError, match="is not a map"):
        ibatm.render(small_config(), overrides={"camera.width.x": 8})
    with pytest.raises(TypeError, match="camera.width"):
        ibatm.render(small_config(), camera__width=object())
    with pytest.raises(ibatm.UsageError, match="threads"):
        ibatm.render(small_config(), threads=-1)


def test_nothing_is_rendered_after_a_config_error(tmp_path):
    # The volume section is checked before loading: a bad key fails fast, not after a load.
    config = small_config(volume={"generator": "shepp_logan", "size": 48, "spacng": [1, 1, 1]})
    with pytest.raises(ibatm.ConfigError) as e:
        ibatm.render(config)
    assert e.value.key == "volume.spacng"
