"""Starts `ibatm explore` for a test and talks to it (shared by tests/explorer and tests/browser)."""
import json
import os
import re
import subprocess
import time
import urllib.error
import urllib.request

PHANTOM = """volume: {generator: shepp_logan, size: 64}
camera: {type: orbit, azimuth: 30, elevation: 20, width: 64, height: 64}
sampling: {step: 1.0}
transfer_function: {opacity_scale: 0.5}
shading: {enabled: true}
compositing: {mode: ibatm, weights: {max_intensity: 1.0}}
"""


class Explorer:
    """One `ibatm explore` process; stop() ends it (by its pid)."""

    def __init__(self, ibatm, config, save_dir, extra=(), timeout=120):
        self.ibatm = ibatm
        self.proc = subprocess.Popen([ibatm, "explore", config, "--port", "0", "--save-dir", save_dir, *extra],
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.url = None
        deadline = time.time() + timeout
        while time.time() < deadline:
            line = self.proc.stdout.readline()
            if not line:
                raise RuntimeError("ibatm explore exited: " + self.proc.stderr.read())
            m = re.search(r"(http://\S+)", line)
            if m:
                self.url = m.group(1)
                break
        if not self.url:
            raise RuntimeError("ibatm explore printed no URL")
        m = re.search(r"\?token=(\w+)", self.url)
        self.token = m.group(1) if m else ""
        self.base = self.url.split("?")[0].rstrip("/")
        self.port = int(self.base.rsplit(":", 1)[1])

    def request(self, path, body=None, method=None, headers=None, token=True, timeout=60):
        """Returns (status, headers, body bytes)."""
        data = None if body is None else (body if isinstance(body, bytes) else json.dumps(body).encode())
        h = {"Content-Type": "application/json"}
        if token and self.token:
            h["X-Ibatm-Token"] = self.token
        h.update(headers or {})
        req = urllib.request.Request(self.base + path, data=data, headers=h,
                                     method=method or ("GET" if data is None else "POST"))
        try:
            with urllib.request.urlopen(req, timeout=timeout) as r:
                return r.status, dict(r.headers), r.read()
        except urllib.error.HTTPError as e:
            return e.code, dict(e.headers), e.read()

    def render(self, state, preview=1):
        return self.request("/api/render", {"set": state, "preview": preview})

    def alive(self):
        status, _, _ = self.request("/api/info")
        return status == 200 and self.proc.poll() is None

    def stop(self):
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        for f in (self.proc.stdout, self.proc.stderr):
            f.close()


def render_error(ibatm, config, key, value, cwd):
    """What `ibatm render CONFIG --set KEY=VALUE` prints on stderr, without its prefix."""
    r = subprocess.run([ibatm, "render", config, "--set", f"{key}={value}", "--quiet"], cwd=cwd,
                       capture_output=True, text=True)
    assert r.returncode != 0, f"ibatm render accepted {key}={value}"
    line = r.stderr.strip()
    assert line.startswith("ibatm: error: "), line
    return line[len("ibatm: error: "):]


def write_phantom(folder):
    path = os.path.join(folder, "phantom.yaml")
    with open(path, "w") as f:
        f.write(PHANTOM)
    return path


def png_rgb(path):
    """A PNG's pixels as RGB8 bytes, rows top first (through oiiotool's binary PPM)."""
    ppm = path + ".ppm"
    subprocess.run(["oiiotool", path, "--ch", "R,G,B", "-d", "uint8", "-o", ppm], check=True, capture_output=True)
    with open(ppm, "rb") as f:
        data = f.read()
    os.remove(ppm)
    fields, pos = [], 0
    while len(fields) < 4:  # "P6", width, height, maxval, then one whitespace byte
        while data[pos:pos + 1].isspace():
            pos += 1
        end = pos
        while not data[end:end + 1].isspace():
            end += 1
        fields.append(data[pos:end])
        pos = end
    return data[pos + 1:]
