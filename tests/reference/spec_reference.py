#!/usr/bin/python3
"""Independent float64 implementation of the ibatm rendering model for the axis camera.

Written only from SPEC.md (the contract) and core/MODEL.md (the project's restatement
and its documented choices); no C++ source was read.  It is the reference that the C++
renderer is checked against (tests/reference/check_against_ibatm.py), so it favours
clarity over speed: one loop over the depth slices, numpy over the image plane.

Array convention: a volume is a numpy array indexed ``vol[i, j, k]`` = voxel (x, y, z),
i.e. shape ``(nx, ny, nz)``, in its native dtype (``load_raw`` gives exactly that).
Spacing is ``(sx, sy, sz)``.  A config is a nested dict with the layout of the YAML
render config (SPEC §8); missing keys take the defaults of SPEC/MODEL.

Library:
    load_raw(path, dims, type, endian, header_bytes) -> native array [x, y, z]
    normalise(vol, window=None) -> (s, nonfinite_count)
    voxel_gradient(s, spacing) -> (..., 3) gradient at voxel centres
    render_axis(vol, spacing, config) -> (H, W, 4) float64 RGBA, row 0 = top
    tonemap(rgb, tonemap_cfg) -> float64 display values y in [0, 1]
    to_png8(y) -> uint8

CLI:
    spec_reference.py CONFIG.yaml [--exr OUT.exr] [--png OUT.png]
renders a raw-volume, axis-camera config (paths resolved as ibatm does: the volume
relative to the config file, outputs relative to the current directory).
"""

import argparse
import math
import os
import sys

import numpy as np

MEASURES = ("max_intensity", "max_gradient", "gradient_increase",
            "intensity_increase", "intensity_difference", "depth")
MODES = ("dvr", "ibatm", "mida", "mip", "mgmp", "minip", "average", "attenuated_mip")
AXES = ("+x", "-x", "+y", "-y", "+z", "-z")

DTYPES = {"uint8": "u1", "uint16": "u2", "int16": "i2", "float32": "f4", "float64": "f8"}


# ----------------------------------------------------------------------------------
# Config access with the defaults of SPEC §8 / MODEL.md
# ----------------------------------------------------------------------------------
def _get(cfg, dotted, default):
    node = cfg
    for key in dotted.split("."):
        if not isinstance(node, dict) or key not in node or node[key] is None:
            return default
        node = node[key]
    return node


# ----------------------------------------------------------------------------------
# MODEL §1: volume and value normalisation
# ----------------------------------------------------------------------------------
def load_raw(path, dims, vtype, endian="little", header_bytes=0):
    """Headerless raw file (after header_bytes), x fastest, then y, then z.
    Returns the native-typed array indexed [x, y, z]."""
    nx, ny, nz = (int(d) for d in dims)
    dt = np.dtype(DTYPES[vtype]).newbyteorder("<" if endian == "little" else ">")
    with open(path, "rb") as f:
        f.seek(int(header_bytes))
        data = np.frombuffer(f.read(nx * ny * nz * dt.itemsize), dtype=dt)
    if data.size != nx * ny * nz:
        raise ValueError(f"{path}: expected {nx * ny * nz} voxels, got {data.size}")
    # File order is (z, y, x) in C order; transpose to [x, y, z].
    return data.reshape(nz, ny, nx).transpose(2, 1, 0)


def normalise(vol, window=None):
    """s = clamp((v - lo) / (hi - lo), 0, 1) in float64.
    Default window: min/max over finite voxels.  hi == lo -> s = 0.
    NaN -> 0, +Inf -> 1, -Inf -> 0.  Returns (s, number of non-finite voxels)."""
    v = np.asarray(vol).astype(np.float64)
    finite = np.isfinite(v)
    nonfinite = int(v.size - np.count_nonzero(finite))
    if window is not None:
        lo, hi = float(window[0]), float(window[1])
    elif np.any(finite):
        lo, hi = float(v[finite].min()), float(v[finite].max())
    else:
        lo = hi = 0.0  # no finite voxel: no range (not specified; s = 0 except +Inf)
    if hi == lo:
        s = np.zeros_like(v)
    else:
        with np.errstate(invalid="ignore"):
            s = np.clip((v - lo) / (hi - lo), 0.0, 1.0)
    s[np.isnan(v)] = 0.0
    s[v == np.inf] = 1.0
    s[v == -np.inf] = 0.0
    return s, nonfinite


# ----------------------------------------------------------------------------------
# MODEL §2: gradients
# ----------------------------------------------------------------------------------
def voxel_gradient(s, spacing):
    """numpy.gradient(s, sx, sy, sz, edge_order=1), 0 along single-voxel axes.
    Returns shape s.shape + (3,)."""
    grad = np.zeros(s.shape + (3,))
    for ax in range(3):
        if s.shape[ax] > 1:
            grad[..., ax] = np.gradient(s, float(spacing[ax]), axis=ax, edge_order=1)
    return grad


def box_diagonal(dims, spacing):
    """L: world length of the diagonal of the voxel-centre box."""
    return math.sqrt(sum(((n - 1) * float(h)) ** 2 for n, h in zip(dims, spacing)))


# ----------------------------------------------------------------------------------
# MODEL §4: classification
# ----------------------------------------------------------------------------------
class TransferFunction:
    """Ramp preset (colour (s,s,s), a = clamp(s*scale, 0, 1)) or control points
    [value, r, g, b, a] (piecewise linear, constant beyond the ends, a*scale clamped)."""

    def __init__(self, tf_cfg):
        tf_cfg = tf_cfg or {}
        self.scale = float(tf_cfg.get("opacity_scale", 1.0))
        pts = tf_cfg.get("points")
        self.points = None
        if pts is not None:
            p = np.array(pts, dtype=np.float64).reshape(-1, 5)
            self.points = p[np.argsort(p[:, 0], kind="stable")]
        thr = tf_cfg.get("thresholds") or {}
        self.ilo, self.ihi = (float(x) for x in thr.get("intensity", [0.0, 1.0]))
        self.glo, self.ghi = (float(x) for x in thr.get("gradient", [0.0, 1.0]))

    def colour(self, s):
        """Unpremultiplied, unshaded TF colour, shape s.shape + (3,)."""
        if self.points is None:
            return np.repeat(np.asarray(s, dtype=np.float64)[..., None], 3, axis=-1)
        xp = self.points[:, 0]
        return np.stack([np.interp(s, xp, self.points[:, c]) for c in (1, 2, 3)], axis=-1)

    def opacity(self, s, g):
        """TF opacity with opacity_scale and the thresholds (inclusive), before the
        step correction."""
        if self.points is None:
            a = np.clip(s * self.scale, 0.0, 1.0)
        else:
            a = np.clip(np.interp(s, self.points[:, 0], self.points[:, 4]) * self.scale,
                        0.0, 1.0)
        # A bound at an end of [0, 1] cuts nothing (MODEL.md §3): interpolation may round
        # s an ulp past the data range.
        cut = ((self.ilo > 0) & (s < self.ilo)) | ((self.ihi < 1) & (s > self.ihi)) | \
              ((self.glo > 0) & (g < self.glo)) | ((self.ghi < 1) & (g > self.ghi))
        return np.where(cut, 0.0, a)


def opacity_correct(a, ratio):
    """a' = 1 - (1 - a)^(Δ/Δ0)."""
    return 1.0 - np.power(1.0 - a, ratio)


def shade(colour, grad, light, sh):
    """MODEL §4 Blinn-Phong headlight: colour*(ambient + diffuse*λ) + specular*λ^n,
    λ = |n·l|; where |∇s| = 0: λ = 1 for diffuse, no specular."""
    amb = float(sh.get("ambient", 0.3))
    dif = float(sh.get("diffuse", 0.7))
    spe = float(sh.get("specular", 0.2))
    shin = float(sh.get("shininess", 20.0))
    mag = np.sqrt(np.sum(grad * grad, axis=-1))
    has_normal = mag > 0.0
    safe = np.where(has_normal, mag, 1.0)
    lam = np.abs(grad @ np.asarray(light, dtype=np.float64)) / safe
    lam_d = np.where(has_normal, lam, 1.0)
    spec = np.where(has_normal, spe * np.power(lam, shin), 0.0)
    return colour * (amb + dif * lam_d)[..., None] + spec[..., None]


# ----------------------------------------------------------------------------------
# Axis camera set-up (MODEL §3 / SPEC §6)
# ----------------------------------------------------------------------------------
def axis_frames(field, axis):
    """Reorders an array indexed [x, y, z, ...] into [sample, u, v, ...]:
    sample 0 is the front (first along the view direction), u = first remaining axis
    in (x, y, z) order (image columns), v = the second (image rows, highest index on
    top)."""
    ax = "xyz".index(axis[1])
    rest = [a for a in range(3) if a != ax]
    order = [ax] + rest + list(range(3, field.ndim))
    f = np.transpose(field, order)
    if axis[0] == "-":
        f = f[::-1]
    return f


def to_image(plane):
    """[u, v, ...] -> image [row, col, ...] with row 0 = highest v."""
    return np.swapaxes(plane, 0, 1)[::-1]


# ----------------------------------------------------------------------------------
# MODEL §5: compositing
# ----------------------------------------------------------------------------------
def render_axis(vol, spacing, config):
    """Renders the axis camera of MODEL §3 and returns (H, W, 4) float64 RGBA (premultiplied
    colour over black, alpha), row 0 = top."""
    config = config or {}
    spacing = tuple(float(h) for h in spacing)
    axis = str(_get(config, "camera.axis", "+z"))
    if axis not in AXES:
        raise ValueError(f"axis {axis!r}")
    mode = str(_get(config, "compositing.mode", "ibatm"))
    if mode not in MODES:
        raise ValueError(f"mode {mode!r}")

    s_vox, _ = normalise(vol, _get(config, "volume.window", None))
    grad_vox = voxel_gradient(s_vox, spacing)
    mag_vox = np.sqrt(np.sum(grad_vox ** 2, axis=-1))
    G = float(mag_vox.max()) if mag_vox.size else 0.0
    g_vox = mag_vox / G if G > 0.0 else np.zeros_like(mag_vox)

    ax = "xyz".index(axis[1])
    delta = spacing[ax]                       # Δ: the view axis' spacing
    delta0 = min(spacing)                     # Δ0: the smallest spacing
    ratio = delta / delta0
    L = box_diagonal(vol.shape, spacing)
    ddepth = delta / L if L > 0.0 else 0.0    # d_i - d_{i-1}
    direction = np.zeros(3)
    direction[ax] = 1.0 if axis[0] == "+" else -1.0
    light = -direction                        # headlight

    S = axis_frames(s_vox, axis)              # [N, U, V]
    Gm = axis_frames(g_vox, axis)
    Gv = axis_frames(grad_vox, axis)          # [N, U, V, 3] world-space gradient
    N = S.shape[0]
    plane = S.shape[1:]

    tf = TransferFunction(_get(config, "transfer_function", {}))
    shading = _get(config, "shading", {}) or {}
    shading_on = bool(shading.get("enabled", False))

    def source(i):
        """Premultiplied (c_src, α_src) of sample i (dvr/ibatm/mida)."""
        colour = tf.colour(S[i])
        if shading_on:
            colour = shade(colour, Gv[i], light, shading)
        a = opacity_correct(tf.opacity(S[i], Gm[i]), ratio)
        return colour * a[..., None], a

    out = np.zeros(plane + (4,))
    if N == 0:
        return to_image(out)

    if mode in ("mip", "minip", "average", "attenuated_mip", "mgmp"):
        if mode == "mip":
            val = S.max(axis=0)
            out[..., :3] = tf.colour(val)
        elif mode == "minip":
            out[..., :3] = tf.colour(S.min(axis=0))
        elif mode == "average":
            out[..., :3] = tf.colour(S).mean(axis=0)
        elif mode == "attenuated_mip":
            att = float(_get(config, "compositing.attenuation", 0.05))
            acc = np.zeros(plane)             # A_i = Δvox Σ_{j<i} s_j
            best = np.full(plane, -np.inf)
            for i in range(N):
                best = np.maximum(best, S[i] * np.exp(-att * acc))
                acc = acc + ratio * S[i]
            out[..., :3] = tf.colour(best)
        else:  # mgmp
            out[..., :3] = Gm.max(axis=0)[..., None]
        out[..., 3] = 1.0
        return to_image(out)

    # --- dvr / ibatm / mida: the front-to-back loop with modulation ---------------
    weights = {}
    if mode == "ibatm":
        for name, w in (_get(config, "compositing.weights", {"max_intensity": 1.0}) or {}).items():
            if name not in MEASURES:
                raise ValueError(f"unknown measure {name!r}")
            if float(w) != 0.0:
                weights[name] = float(w)
    gamma = float(_get(config, "compositing.gamma", 0.0))
    blend = str(_get(config, "compositing.mida_blend", "post"))
    if mode == "mida" and blend not in ("post", "in_loop"):
        raise ValueError(f"mida_blend {blend!r}")

    c = np.zeros(plane + (3,))
    alpha = np.zeros(plane)
    # MIDA γ > 0, post: a plain MIP accumulated on the side.
    # MIDA γ > 0, in_loop: r = (c, alpha) is blended every step.
    max_s = None
    max_g = None
    prev_s = None
    prev_g = None
    for i in range(N):
        s_i, g_i = S[i], Gm[i]
        if i == 0:
            deltas = {k: np.zeros(plane) for k in MEASURES}
        else:
            deltas = {
                "max_intensity": np.maximum(0.0, s_i - max_s),
                "max_gradient": np.maximum(0.0, g_i - max_g),
                "gradient_increase": np.maximum(0.0, g_i - prev_g),
                "intensity_increase": np.maximum(0.0, s_i - prev_s),
                "intensity_difference": np.abs(s_i - prev_s),
                "depth": np.full(plane, ddepth),
            }
        c_src, a_src = source(i)

        if mode in ("dvr", "ibatm"):
            total = np.zeros(plane)
            for name, w in weights.items():
                total = total + w * deltas[name]
            beta = 1.0 - np.clip(total, 0.0, 1.0)
            alpha = beta * alpha
            c = c + (1.0 - alpha)[..., None] * c_src
            alpha = alpha + (1.0 - alpha) * a_src
        else:  # mida
            d = deltas["max_intensity"]
            # γ > 0 (either blend) runs MIDA with γ = 0 and blends with MIP.
            beta = 1.0 - d * (1.0 + min(gamma, 0.0))
            c_m = beta[..., None] * c
            a_m = beta * alpha
            c_m = c_m + (1.0 - a_m)[..., None] * c_src
            a_m = a_m + (1.0 - a_m) * a_src
            if blend == "in_loop" and gamma > 0.0:
                new_max = (s_i > max_s) if i > 0 else np.ones(plane, dtype=bool)
                c_mip = np.where(new_max[..., None], tf.colour(s_i), c)
                a_mip = np.where(new_max, 1.0, alpha)
                c = gamma * c_mip + (1.0 - gamma) * c_m
                alpha = gamma * a_mip + (1.0 - gamma) * a_m
            else:
                c, alpha = c_m, a_m

        max_s = s_i.copy() if i == 0 else np.maximum(max_s, s_i)
        max_g = g_i.copy() if i == 0 else np.maximum(max_g, g_i)
        prev_s, prev_g = s_i, g_i

    if mode == "mida" and gamma > 0.0 and blend == "post":
        mip_c = tf.colour(S.max(axis=0))
        c = (1.0 - gamma) * c + gamma * mip_c
        alpha = (1.0 - gamma) * alpha + gamma * 1.0

    out[..., :3] = c
    out[..., 3] = alpha
    return to_image(out)


# ----------------------------------------------------------------------------------
# SPEC §5 / MODEL §6: tone mapping
# ----------------------------------------------------------------------------------
def tonemap(rgb, tm=None):
    """y = clamp(contrast*(brightness*c - 0.5) + 0.5, 0, 1)^(1/gamma)."""
    tm = tm or {}
    b = float(tm.get("brightness", 1.0))
    k = float(tm.get("contrast", 1.0))
    gam = float(tm.get("gamma", 1.0))
    y = np.clip(k * (b * np.asarray(rgb, dtype=np.float64) - 0.5) + 0.5, 0.0, 1.0)
    return np.power(y, 1.0 / gam)


def to_png8(y):
    """Round to nearest 8-bit level."""
    return np.floor(np.asarray(y) * 255.0 + 0.5).astype(np.uint8)


# ----------------------------------------------------------------------------------
# CLI
# ----------------------------------------------------------------------------------
def load_config_volume(cfg, config_path):
    vcfg = cfg["volume"]
    path = vcfg["path"]
    if not os.path.isabs(path):
        path = os.path.join(os.path.dirname(os.path.abspath(config_path)), path)
    vol = load_raw(path, vcfg["dims"], vcfg.get("type", "uint8"), vcfg.get("endian", "little"),
                   vcfg.get("header_bytes", 0))
    return vol, tuple(vcfg.get("spacing", [1.0, 1.0, 1.0]))


def write_exr(path, rgba):
    import OpenImageIO as oiio
    h, w, _ = rgba.shape
    spec = oiio.ImageSpec(w, h, 4, "float")
    spec.channelnames = ("R", "G", "B", "A")
    out = oiio.ImageOutput.create(path)
    out.open(path, spec)
    out.write_image(np.ascontiguousarray(rgba, dtype=np.float32))
    out.close()


def write_png(path, rgb8):
    import OpenImageIO as oiio
    h, w, _ = rgb8.shape
    out = oiio.ImageOutput.create(path)
    out.open(path, oiio.ImageSpec(w, h, 3, "uint8"))
    out.write_image(np.ascontiguousarray(rgb8))
    out.close()


def main(argv=None):
    import yaml
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("config")
    ap.add_argument("--exr")
    ap.add_argument("--png")
    args = ap.parse_args(argv)
    with open(args.config) as f:
        cfg = yaml.safe_load(f)
    if _get(cfg, "camera.type", "axis") != "axis":
        sys.exit("spec_reference.py: only the axis camera is implemented")
    vol, spacing = load_config_volume(cfg, args.config)
    img = render_axis(vol, spacing, cfg)
    if args.exr:
        write_exr(args.exr, img)
    if args.png:
        write_png(args.png, to_png8(tonemap(img[..., :3], _get(cfg, "tonemap", {}))))
    print(f"rendered {img.shape[1]}x{img.shape[0]}, max colour {img[..., :3].max():.6g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
