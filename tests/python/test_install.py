"""`cmake --install` puts the package where Debian's python3 finds it under the prefix."""
import os
import subprocess
import sys

import pytest

BINARY_DIR = os.environ.get("IBATM_BINARY_DIR")


@pytest.mark.skipif(not BINARY_DIR, reason="IBATM_BINARY_DIR (the build folder) is not set")
def test_the_installed_package_imports_and_renders(tmp_path):
    cmake = os.environ.get("IBATM_CMAKE", "cmake")
    subprocess.run([cmake, "--install", BINARY_DIR, "--prefix", str(tmp_path)], check=True, capture_output=True)
    site = tmp_path / "lib" / ("python%d.%d" % sys.version_info[:2]) / "dist-packages"
    assert (site / "ibatm" / "__init__.py").is_file()
    script = ("import ibatm; assert ibatm.__file__.startswith(%r), ibatm.__file__; "
              "r = ibatm.render({'volume': {'generator': 'sphere', 'size': 16}, 'camera': {'width': 8}}); "
              "print(r.hdr.shape)") % str(site)
    env = dict(os.environ, PYTHONPATH=str(site))
    out = subprocess.run([sys.executable, "-c", script], check=True, capture_output=True, text=True, env=env,
                         cwd=str(tmp_path))
    assert out.stdout.strip() == "(16, 16, 4)"
