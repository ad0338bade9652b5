#!/usr/bin/env bash
# Process start and whole-render times of two ibatm binaries (results/startup/README.md).
#   bash results/startup/measure.sh BEFORE_IBATM AFTER_IBATM [ML256_F32_RAW]
# BEFORE/AFTER: ibatm executables (e.g. a build of the branch point, and build/ibatm).
# ML256_F32_RAW: the peers' 256³ float32 Marschner–Lobb file (../shared/peers/gen_ml.py).
set -euo pipefail
before=$(realpath "$1") after=$(realpath "$2") raw=$(realpath "${3:-/tmp/peers/ml256_f32.raw}")
here=$(cd "$(dirname "$0")" && pwd) repo=$(cd "$here/../.." && pwd)
work=$(mktemp -d) && trap 'rm -rf "$work"' EXIT
cd "$work"

echo "## libraries"
for b in "$before" "$after"; do
  echo "$b: $(ldd "$b" | wc -l) shared objects; DT_NEEDED: $(readelf -d "$b" | grep -c NEEDED)"
  LD_DEBUG=statistics "$b" --help 2>&1 >/dev/null | grep -E "total startup time|number of relocations:|relative relocations" | sed 's/^ *[0-9]*: */    /'
done

tiny=(render "$repo/configs/demo/fig1_phantom.yaml" --set camera.width=32 --set camera.height=32
      --set volume.size=32 --set output.hdr=tiny.exr --set output.ldr=tiny.png --quiet)
echo "## hyperfine"
hyperfine -N -w 3 -r "${RUNS:-30}" --export-json start.json \
  -n "before --help" "$before --help" -n "after --help" "$after --help" \
  -n "before measures" "$before measures" -n "after measures" "$after measures" \
  -n "before tiny render" "$before ${tiny[*]}" -n "after tiny render" "$after ${tiny[*]}" >/dev/null
/usr/bin/python3 - <<'PY'
import json
print("| command | wall mean ± σ ms | wall min ms | user ms | sys ms |")
print("|---|---|---|---|---|")
for r in json.load(open("start.json"))["results"]:
    print(f"| {r['command']} | {r['mean']*1e3:.0f} ± {r['stddev']*1e3:.0f} | {r['min']*1e3:.0f} "
          f"| {r['user']*1e3:.0f} | {r['system']*1e3:.0f} |")
PY

echo "## 256³ float32, max_intensity + max_gradient, the peers' view (wall - render_ms)"
/usr/bin/python3 - "$before" "$after" "$raw" "$repo/configs/bench/peer_view_ml256.yaml" <<'PY'
import json, subprocess, sys, time, resource, os
before, after, raw, cfg = sys.argv[1:5]
args = ["render", cfg, "--set", "volume={path: %s, dims: [256, 256, 256], type: float32}" % raw,
        "--set", "compositing={mode: ibatm, weights: {max_intensity: 1.0, max_gradient: 1.0}}",
        "--set", "output={hdr: out.exr, ldr: out.png}", "--stats", "stats.json", "--quiet"]
rows = {before: [], after: []}
for _ in range(int(os.environ.get("RENDERS", "5"))):
    for exe in (before, after):           # interleaved A/B
        t = time.perf_counter()
        p = subprocess.Popen([exe] + args)
        _, status, ru = os.wait4(p.pid, 0)
        wall = (time.perf_counter() - t) * 1e3
        assert status == 0, exe
        s = json.load(open("stats.json"))
        rows[exe].append((wall, s["render_ms"], (ru.ru_utime + ru.ru_stime) * 1e3,
                          s["load_ms"], s["gradient_ms"], s["skip_grid_ms"]))
print("| binary | whole ms (min / median) | render_ms | whole − render_ms | CPU ms | load_ms | gradient_ms | skip_grid_ms |")
print("|---|---|---|---|---|---|---|---|")
for exe, name in ((before, "before"), (after, "after")):
    r = sorted(rows[exe])
    med = r[len(r) // 2]
    best = min(rows[exe], key=lambda x: x[0] - x[1])
    print(f"| {name} | {r[0][0]:.0f} / {med[0]:.0f} | {med[1]:.0f} | {best[0]-best[1]:.0f} (best) | {med[2]:.0f} "
          f"| {med[3]:.0f} | {med[4]:.0f} | {med[5]:.0f} |")
PY
