"""Measure plugins (core/measure_plugin.h) from Python: load_plugin, a config's
`plugins:`, IBATM_PLUGIN_PATH and measures(plugins=...), as the command line loads them.
The plugins are those the tests build (tests/CMakeLists.txt): the template's
iso_crossing and two libraries the loader must refuse."""
import os
import subprocess
import sys

import pytest

import ibatm
from conftest import render_cli, run_cli, same_bits, small_config, write_yaml

PLUGIN_DIR = os.environ.get("IBATM_TEST_PLUGIN_DIR", "")
EXAMPLE = os.path.join(PLUGIN_DIR, "libiso_crossing.so")
CONFIG = small_config(compositing={"mode": "ibatm", "weights": {"iso_crossing": 1.0},
                                   "measures": {"iso_crossing": {"level": 0.25}}})

pytestmark = pytest.mark.skipif(not os.path.isfile(EXAMPLE), reason="the test plugins are not built")


def fresh_python(code, **env):
    """Runs `code` in a new interpreter (no plugin loaded yet); returns its stdout."""
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=dict(os.environ, **env))
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


def test_a_configs_plugins_load_relative_to_it_and_render_the_command_lines_bits(tmp_path):
    config = dict(CONFIG, plugins=[os.path.relpath(EXAMPLE, tmp_path)])
    path = write_yaml(tmp_path / "iso.yaml", config)
    cli_hdr, cli_display, _ = render_cli(tmp_path, path)
    r = ibatm.render(path)
    assert same_bits(r.hdr, cli_hdr) and (r.display == cli_display).all()
    dvr = ibatm.render(path, compositing__weights={"iso_crossing": 0.0})
    assert not same_bits(r.hdr, dvr.hdr)  # the measure did something


def test_load_plugin_adds_its_measures_once():
    names = ibatm.load_plugin(EXAMPLE)
    assert names in ([], ["iso_crossing"])  # [] when a test before loaded it
    assert ibatm.load_plugin(EXAMPLE) == []
    listed = {m["name"]: m for m in ibatm.measures(plugins=[EXAMPLE])}
    assert listed["iso_crossing"]["origin"] == os.path.realpath(EXAMPLE)
    assert listed["iso_crossing"]["needs"] == "s"
    cli = run_cli(["measures", "--plugin", EXAMPLE]).stdout.splitlines()[1:]
    assert {line.split()[0] for line in cli if line.strip()} <= set(listed)


def test_without_the_plugin_its_measure_is_unknown_and_load_plugin_makes_it_known():
    out = fresh_python("""
import ibatm, sys
sys.path.insert(0, %r)
from conftest import small_config
config = %r
try:
    ibatm.render(config)
    print("rendered")
except ibatm.ConfigError as e:
    print("unknown:", e.key)
print(ibatm.load_plugin(%r))
print(ibatm.render(config).hdr[..., 3].max() > 0)
""" % (os.path.dirname(__file__), CONFIG, EXAMPLE))
    assert out.split("\n")[:3] == ["unknown: compositing.weights.iso_crossing", "['iso_crossing']", "True"]


def test_plugins_of_ibatm_plugin_path_load_on_first_use():
    out = fresh_python("import ibatm; print([m['origin'] for m in ibatm.measures() if m['name'] == 'iso_crossing'])",
                       IBATM_PLUGIN_PATH=EXAMPLE)
    assert out.strip() == str([os.path.realpath(EXAMPLE)])
    out = fresh_python("""
import ibatm
for _ in range(2):
    try:
        ibatm.measures()
    except ibatm.IoError as e:
        print(e.path)
""", IBATM_PLUGIN_PATH="/no/such/plugins")
    assert out.split() == ["/no/such/plugins"] * 2


def test_bad_plugins_raise_the_command_lines_errors(tmp_path):
    cases = {"libibatm_test_plugin_bad_abi.so": "ABI version", "libibatm_test_plugin_no_entry.so": "not an ibatm",
             "no_such.so": "cannot load"}
    for name, message in cases.items():
        path = os.path.join(PLUGIN_DIR, name)
        with pytest.raises(ibatm.IoError, match=message) as e:
            ibatm.load_plugin(path)
        assert e.value.path == path
        cli = run_cli(["measures", "--plugin", path], check=False)
        assert cli.returncode == e.value.exit_code and str(e.value) in cli.stderr
    with pytest.raises(ibatm.ConfigError) as e:
        ibatm.render(dict(CONFIG, plugins={"lib": "libiso_crossing.so"}))
    assert e.value.key == "plugins"
