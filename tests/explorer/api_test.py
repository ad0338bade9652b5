#!/usr/bin/env python3
"""The HTTP API of `ibatm explore` (label `explorer`): bad requests get 400 with the
message `ibatm render` prints, concurrency, superseding, the token, the save folder,
a bit-for-bit saved config, and a few thousand random malformed requests that must
leave the server up. Loopback only.

Usage: api_test.py IBATM
"""
import concurrent.futures
import json
import os
import random
import shutil
import socket
import subprocess
import sys
import tempfile
import threading
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from explorer_server import Explorer, png_rgb, render_error, write_phantom  # noqa: E402

IBATM = None


class ApiTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.work = tempfile.mkdtemp(prefix="ibatm_explorer_api_")
        cls.config = write_phantom(cls.work)
        cls.saves = os.path.join(cls.work, "saves")
        cls.server = Explorer(IBATM, cls.config, cls.saves)

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()
        shutil.rmtree(cls.work, ignore_errors=True)

    def test_page_and_info(self):
        status, headers, body = self.server.request("/")
        self.assertEqual(status, 200)
        page = body.decode()
        self.assertIn('id="frame"', page)
        self.assertNotIn("http://", page.replace("http://www.w3.org", ""))  # nothing fetched from elsewhere
        status, _, body = self.server.request("/api/info")
        info = json.loads(body)
        listed = subprocess.run([IBATM, "measures"], capture_output=True, text=True).stdout
        for m in info["measures"]:
            self.assertIn(m["name"], listed)
        self.assertEqual(len(info["measures"]), len([m for m in info["measures"] if m["name"] in listed]))
        self.assertEqual(info["base"]["compositing.weights.max_intensity"], 1.0)

    def test_render_frame_and_preview(self):
        status, h, body = self.server.render({"camera.azimuth": 40})
        self.assertEqual(status, 200)
        self.assertEqual((h["X-Ibatm-Width"], h["X-Ibatm-Height"]), ("64", "64"))
        self.assertEqual(len(body), 64 * 64 * 3)
        self.assertGreater(max(body), 0)
        status, h, body = self.server.render({"camera.azimuth": 40}, preview=4)
        self.assertEqual((status, h["X-Ibatm-Width"], len(body)), (200, "16", 16 * 16 * 3))
        _, _, other = self.server.render({"camera.azimuth": 40, "compositing.weights.max_gradient": 2})
        _, _, same = self.server.render({"camera.azimuth": 40})
        _, _, again = self.server.render({"camera.azimuth": 40})
        self.assertNotEqual(other, same)
        self.assertEqual(same, again)
        # RGBA (the page's): the same bytes with alpha 255.
        status, _, rgba = self.server.request("/api/render", {"set": {"camera.azimuth": 40}, "format": "rgba"})
        self.assertEqual((status, len(rgba)), (200, 64 * 64 * 4))
        self.assertEqual(bytes(b for i, b in enumerate(rgba) if i % 4 != 3), same)
        self.assertEqual(set(rgba[3::4]), {255})
        for bad in ("RGB", "png", 3):
            status, _, body = self.server.request("/api/render", {"set": {}, "format": bad})
            self.assertEqual(status, 400, bad)
            self.assertIn('"format"', json.loads(body)["error"])

    def test_weight_moves_are_recomposited(self):
        """With "recomposite", a frame that moves only weights after another is composited
        from the runs recorded (X-Ibatm-Recomposited), within one display level of the
        render in a few pixels; another view is rendered as such."""
        def frame(set_, recomposite=True):
            return self.server.request("/api/render", {"set": set_, "recomposite": recomposite})
        view = {"camera.azimuth": 71, "compositing.weights.max_intensity": 1.0}
        status, h, _ = frame(view)
        self.assertEqual(status, 200)
        self.assertNotIn("X-Ibatm-Recomposited", h)  # nothing recorded for a first view
        for w in (0.5, 1.5, 0.0, 3.0):
            moved = dict(view, **{"compositing.weights.max_gradient": w})
            status, h, fast = frame(moved)
            self.assertEqual(status, 200)
            self.assertEqual(h.get("X-Ibatm-Recomposited"), "max_gradient,max_intensity", w)
            _, h_exact, exact = frame(moved, recomposite=False)
            self.assertNotIn("X-Ibatm-Recomposited", h_exact)
            diffs = [abs(a - b) for a, b in zip(fast, exact) if a != b]
            self.assertLessEqual(max(diffs, default=0), 1, w)
            self.assertLess(len(diffs), len(exact) // 1000, w)
        status, h, _ = frame(dict(view, **{"camera.azimuth": 72}))
        self.assertNotIn("X-Ibatm-Recomposited", h)  # another view: rendered
        for bad in ("yes", 1, None):
            status, _, body = self.server.request("/api/render", {"set": view, "recomposite": bad})
            self.assertEqual(status, 400, bad)
            self.assertIn('"recomposite"', json.loads(body)["error"])

    def test_record_at_rest(self):
        """/api/record records the frame on screen: the first weight move after it is
        composited; a dvr frame records nothing."""
        view = {"camera.azimuth": 83, "compositing.weights.max_intensity": 1.0}
        status, _, body = self.server.request("/api/record", {"set": view})
        self.assertEqual(status, 200)
        self.assertEqual(json.loads(body)["recorded"], ["max_intensity"])
        moved = dict(view, **{"compositing.weights.max_intensity": 2.5})
        status, h, _ = self.server.request("/api/render", {"set": moved, "recomposite": True})
        self.assertEqual((status, h.get("X-Ibatm-Recomposited")), (200, "max_intensity"))
        status, _, body = self.server.request("/api/record", {"set": dict(view, **{"compositing.mode": "dvr"})})
        self.assertEqual((status, json.loads(body)["recorded"]), (200, []))
        status, _, body = self.server.request("/api/record", {"set": {"camera.width": 0}})
        self.assertEqual(status, 400)

    def test_bad_values_get_the_render_message(self):
        cases = [("compositing.weights.max_gradient", "-1"), ("compositing.weights.max_gradiant", "1"),
                 ("compositing.mode", "ibatn"), ("camera.width", "0"), ("sampling.step", "abc"),
                 ("camera.widht", "3"), ("tonemap.gamma", "0"), ("transfer_function.thresholds.intensity", "[0.9, 0.1]"),
                 ("sampling.offset", "1.5"), ("shading.enabled", "maybe")]
        for key, value in cases:
            with self.subTest(key=key, value=value):
                status, _, body = self.server.render({key: value})
                self.assertEqual(status, 400, body)
                expected = render_error(IBATM, self.config, key, value, self.work)
                self.assertEqual(json.loads(body)["error"], expected)
        self.assertTrue(self.server.alive())

    def test_files_and_sizes_refused(self):
        for key, value in [("volume.path", "/etc/passwd"), ("volume", "{generator: sphere}"),
                           ("output.hdr", "/tmp/x.exr"), ("plugins", "[/tmp/x.so]")]:
            status, _, body = self.server.render({key: value})
            self.assertEqual(status, 400)
            self.assertIn("parameters only", json.loads(body)["error"])
        status, _, body = self.server.render({"camera.width": 8192, "camera.height": 8192})
        self.assertEqual(status, 400)
        self.assertIn("at most", json.loads(body)["error"])
        status, _, body = self.server.render({"sampling.step": 0.0001, "camera.width": 4096, "camera.height": 4096})
        self.assertEqual(status, 400)
        status, _, _ = self.server.request("/api/render", b'{"set": {"a": "' + b"x" * 100000 + b'"}}')
        self.assertEqual(status, 413)
        for name in ["..", "/", "", "...", "\u00e9\u00e9"]:
            status, _, body = self.server.request("/api/save", {"name": name, "set": {}})
            self.assertEqual(status, 400, name)
        status, _, body = self.server.request("/api/save", {"name": "../../etc/evil", "set": {}})
        self.assertEqual((status, json.loads(body)["file"]), (200, "etc_evil.yaml"))
        for root, _, files in os.walk(self.work):
            if not root.startswith(self.saves):
                self.assertFalse([f for f in files if "evil" in f], root)

    def test_save_reproduces_the_frame(self):
        state = {"compositing.weights.max_gradient": 0.37, "camera.azimuth": 12.3456789012345,
                 "transfer_function.thresholds.intensity": [0.1, 0.9], "tonemap.gamma": 1.3}
        status, _, frame = self.server.render(state)
        self.assertEqual(status, 200)
        self.assertEqual(self.server.request("/api/save", {"name": "my view", "set": state})[0], 200)
        self.assertEqual(self.server.request("/api/export", {"name": "my view", "set": state})[0], 200)
        out = os.path.join(self.work, "rerender")
        os.makedirs(out, exist_ok=True)
        subprocess.run([IBATM, "render", os.path.join(self.saves, "my_view.yaml"), "--quiet",
                        "--set", "output.hdr=r.exr", "--set", "output.ldr=r.png"], cwd=out, check=True)
        # The EXRs differ only in their DateTime attribute: compare the pixels exactly.
        same = subprocess.run(["idiff", "-fail", "0", "-warn", "0", os.path.join(out, "r.exr"),
                               os.path.join(self.saves, "my_view.exr")], capture_output=True, text=True)
        self.assertEqual(same.returncode, 0, same.stdout)
        with open(os.path.join(out, "r.png"), "rb") as a, open(os.path.join(self.saves, "my_view.png"), "rb") as b:
            self.assertEqual(a.read(), b.read())
        # The frame the page was sent holds the PNG's pixels.
        self.assertEqual(png_rgb(os.path.join(out, "r.png")), frame)
        # So does one at gamma 1 (where frameBytes skips the power) with brightness and contrast.
        toned = dict(state, **{"tonemap.brightness": 1.7, "tonemap.contrast": 1.2, "tonemap.gamma": 1.0})
        _, _, toned_frame = self.server.render(toned)
        self.assertEqual(self.server.request("/api/export", {"name": "toned", "set": toned})[0], 200)
        self.assertEqual(png_rgb(os.path.join(self.saves, "toned.png")), toned_frame)

    def test_experiment_variants(self):
        body = {"experiment": "trial", "variant": "bones", "set": {"compositing.weights.max_gradient": 1.5}}
        status, _, r = self.server.request("/api/experiment", body)
        self.assertEqual((status, json.loads(r)["file"]), (200, "trial.yaml"))
        status, _, r = self.server.request("/api/experiment", dict(body, variant="soft", set={"tonemap.brightness": 2}))
        self.assertEqual(status, 200)
        status, _, r = self.server.request("/api/experiment", body)
        self.assertEqual(status, 400)
        self.assertIn("already", json.loads(r)["error"])
        status, _, r = self.server.request("/api/experiment", dict(body, variant="bad", set={"camera.zoom": -1}))
        self.assertEqual(status, 400)
        with open(os.path.join(self.saves, "trial.yaml")) as f:
            text = f.read()
        self.assertIn("bones:", text)
        self.assertIn("soft:", text)
        self.assertNotIn("bad:", text)
        run = subprocess.run([IBATM, "run", os.path.join(self.saves, "trial.yaml"), "--jobs", "1"],
                             cwd=self.work, capture_output=True, text=True)
        self.assertEqual(run.returncode, 0, run.stdout + run.stderr)

    def test_neighbourhood_thumbnails(self):
        state = {"compositing.weights.max_gradient": 0.5, "camera.width": 64, "camera.height": 48}
        status, h, body = self.server.request("/api/neighbourhood", {"set": state, "size": 32})
        self.assertEqual(status, 200)
        labels = json.loads(h["X-Ibatm-Thumbs"])
        info = json.loads(self.server.request("/api/info")[2])
        available = [m["name"] for m in info["measures"] if m["available"]]
        self.assertEqual([t["measure"] for t in labels], [n for n in available for _ in (0, 1)])
        offset = 0
        for t in labels:
            self.assertEqual((t["width"], t["height"]), (32, 24))
            thumb = body[offset:offset + 32 * 24 * 3]
            offset += len(thumb)
            one = dict(state, **{"compositing.weights." + t["measure"]: t["weight"], "camera.width": 32,
                                 "camera.height": 24})
            _, _, alone = self.server.render(one)
            # The batch is within 1e-6 of each separate render: at most one step of 8 bits.
            self.assertLessEqual(max(abs(a - b) for a, b in zip(thumb, alone)), 1, t)
        self.assertEqual(offset, len(body))
        grad = [t for t in labels if t["measure"] == "max_gradient"]
        self.assertEqual([t["weight"] for t in grad], [0.25, 0.75])
        status, h, body = self.server.request("/api/neighbourhood", {"set": {"compositing.mode": "dvr"}})
        self.assertEqual((status, json.loads(h["X-Ibatm-Thumbs"]), body), (200, [], b""))

    def test_concurrent_requests(self):
        states = [{"camera.azimuth": a, "compositing.weights.max_gradient": a / 100} for a in range(0, 80, 10)]
        reference = {}
        for s in states:
            status, _, body = self.server.render(s)
            self.assertEqual(status, 200)
            reference[json.dumps(s)] = body

        def one(s):
            return s, self.server.render(s)

        with concurrent.futures.ThreadPoolExecutor(8) as pool:
            results = list(pool.map(one, states * 3))
        shown = 0
        for s, (status, _, body) in results:
            self.assertIn(status, (200, 204))
            if status == 200:
                shown += 1
                self.assertEqual(body, reference[json.dumps(s)])
        self.assertGreater(shown, 0)
        self.assertTrue(self.server.alive())

    def test_newer_request_supersedes(self):
        slow = {"camera.width": 512, "camera.height": 512, "sampling.step": 0.2}
        start = time.time()
        status, _, _ = self.server.render(slow)
        alone = time.time() - start
        self.assertEqual(status, 200)
        result = {}

        def first():
            t = time.time()
            result["slow"] = self.server.render(slow)[0], time.time() - t

        t = threading.Thread(target=first)
        t.start()
        time.sleep(min(0.2, alone / 4))
        status, _, _ = self.server.render({"camera.azimuth": 5})
        t.join()
        self.assertEqual(status, 200)
        self.assertEqual(result["slow"][0], 204, "the older frame was not superseded")
        print(f"superseding: a {alone * 1e3:.0f} ms frame stopped after {result['slow'][1] * 1e3:.0f} ms", flush=True)
        self.assertLess(result["slow"][1], alone)

    def test_port_in_use(self):
        r = subprocess.run([IBATM, "explore", self.config, "--port", str(self.server.port), "--save-dir", self.saves],
                           capture_output=True, text=True, timeout=120)
        self.assertEqual(r.returncode, 4, r.stdout + r.stderr)
        self.assertIn("cannot listen there", r.stderr)

    def test_client_that_disconnects(self):
        slow = {"camera.width": 512, "camera.height": 512, "sampling.step": 0.2, "camera.azimuth": 1}
        start = time.time()
        self.assertEqual(self.server.render(slow)[0], 200)
        alone = time.time() - start
        body = json.dumps({"set": slow}).encode()
        s = socket.create_connection(("127.0.0.1", self.server.port))
        s.sendall(b"POST /api/render HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                  b"Content-Length: " + str(len(body)).encode() + b"\r\n\r\n" + body)
        time.sleep(min(0.2, alone / 4))
        s.close()
        # An export supersedes nothing but waits for the render lock: it is quick only
        # when the hung-up client's render stopped.
        start = time.time()
        status, _, _ = self.server.request("/api/export", {"name": "after_hangup", "set": {"camera.width": 8,
                                                                                          "camera.height": 8}})
        waited = time.time() - start
        self.assertEqual(status, 200)
        print(f"hang-up: a {alone * 1e3:.0f} ms frame, the next render waited {waited * 1e3:.0f} ms", flush=True)
        self.assertLess(waited, alone * 0.75)

    def test_random_malformed_requests(self):
        rng = random.Random(18)
        keys = ["camera.width", "camera.azimuth", "compositing.mode", "compositing.weights.max_gradient",
                "sampling.step", "tonemap.gamma", "transfer_function.thresholds.intensity", "volume.path",
                "a", "", ".", "camera..x", "camera.width.x", "compositing.weights", "x" * 200]
        values = [0, -1, 1e308, -1e308, 1.5, "", "[", "{a: [}", "!!binary x", "*alias", "&a [1]", True, None,
                  [1], [[1, 2]], {"a": 1}, "ibatm", "\u0000", "1e999", "-.inf", ".nan", 2 ** 63, "\xff" * 3]
        paths = ["/api/render", "/api/save", "/api/export", "/api/experiment", "/api/neighbourhood", "/api/nope",
                 "/../../etc/passwd", "/%00", "/api/render?x=" + "a" * 9000]
        statuses = {}
        deadline = time.time() + 45
        count = 0
        while count < 3000 and time.time() < deadline:
            kind = rng.random()
            if kind < 0.15:  # raw bytes on a socket
                s = socket.create_connection(("127.0.0.1", self.server.port), timeout=5)
                s.sendall(bytes(rng.randrange(256) for _ in range(rng.randrange(1, 300))))
                s.close()
                count += 1
                continue
            if kind < 0.3:
                body = bytes(rng.randrange(256) for _ in range(rng.randrange(0, 200)))
            else:
                state = {rng.choice(keys): rng.choice(values) for _ in range(rng.randrange(0, 4))}
                msg = {"set": state, "preview": rng.choice([1, 4, 0, 99, "x", 16]),
                       "name": rng.choice(["a", "..", "", 3, None]), "experiment": "e", "variant": rng.choice(["v", "w"])}
                if rng.random() < 0.2:
                    msg = rng.choice([[], 1, "s", None, {"set": []}, {"set": "x"}])
                body = json.dumps(msg).encode()
            path = rng.choice(paths)
            method = "POST" if rng.random() < 0.85 else rng.choice(["GET", "PUT", "DELETE", "PATCH"])
            try:
                status, _, _ = self.server.request(path, body if method != "GET" else None, method=method, timeout=30)
            except Exception as e:  # noqa: BLE001 - a refused or reset connection is a failure
                self.fail(f"request {count} ({method} {path}) failed: {e}")
            statuses[status] = statuses.get(status, 0) + 1
            self.assertNotEqual(status, 500, f"{method} {path} {body[:200]!r}")
            count += 1
        print(f"random requests: {count} sent, statuses {sorted(statuses.items())}", flush=True)
        self.assertGreater(count, 500)
        self.assertTrue(self.server.alive())


class TokenTest(unittest.TestCase):
    def test_token_needed_off_loopback_default(self):
        work = tempfile.mkdtemp(prefix="ibatm_explorer_token_")
        try:
            # 127.0.0.2 is loopback too, but not the default address: the token is required.
            server = Explorer(IBATM, write_phantom(work), os.path.join(work, "saves"), ["--host", "127.0.0.2"])
            try:
                self.assertRegex(server.token, r"^[0-9a-f]{32}$")
                self.assertEqual(server.request("/api/info", token=False)[0], 403)
                self.assertEqual(server.request("/", token=False)[0], 403)
                self.assertEqual(server.request("/api/info", token=False, headers={"X-Ibatm-Token": "0" * 32})[0], 403)
                self.assertEqual(server.request("/api/render", {"set": {}}, token=False)[0], 403)
                self.assertEqual(server.request("/api/info")[0], 200)
                self.assertEqual(server.request("/?token=" + server.token, token=False)[0], 200)
            finally:
                server.stop()
        finally:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    IBATM = os.path.abspath(sys.argv.pop(1))
    unittest.main(verbosity=2)
