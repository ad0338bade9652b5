"""ibatm: Importance-Based Accumulated Transparency Modulation volume rendering.

The C++ renderer for Python notebooks (README.md beside this package's sources):

    import ibatm, numpy as np
    vol = ibatm.Volume(np.fromfile("engine.raw", np.uint8).reshape(128, 256, 256))
    hdr, display, stats, config = ibatm.render({"compositing": {"mode": "dvr"}}, volume=vol)

A config is what ``ibatm render`` reads: a path, YAML text or a dict. Overrides are
dotted keys, as ``--set KEY=VALUE``: ``overrides={"compositing.weights.depth": 50}``, or
keyword arguments with ``__`` for each dot: ``compositing__weights__depth=50``.
Errors are ibatm.Error subclasses carrying the command line's message (ConfigError
also its file, line, column and key).
"""

import os
import sys

# Global symbols: ibatm's own modules (core/module_loader.h: OpenVDB, OpenImageIO), loaded
# on first use, bind to the core that the extension holds, as they do to the executable's.
_flags = sys.getdlopenflags()
sys.setdlopenflags(_flags | os.RTLD_GLOBAL)
from . import _ibatm  # noqa: E402
sys.setdlopenflags(_flags)

from ._ibatm import (ConfigError, Error, IoError, Segment, UsageError, ValueError,  # noqa: F401
                     load_plugin, read_image, tonemap, write_image)

__all__ = ["Volume", "render", "render_batch", "measures", "compare", "run", "register_measure", "load_plugin",
           "read_image", "write_image", "tonemap", "RenderResult", "Segment",
           "Error", "ConfigError", "IoError", "ValueError", "UsageError"]


class RenderResult:
    """One render; unpacks as ``hdr, display, stats, config = ibatm.render(...)``.

    hdr      float32 H x W x 4: the HDR colour and alpha, as `ibatm render` writes the EXR
             (the render's own buffer, not a copy)
    display  uint8 H x W x 3: the tone-mapped image, as it writes the PNG (made on first
             use: tone mapping takes a few milliseconds at 512 x 512)
    stats    dict: the keys of `ibatm render --stats` (render_ms, samples_evaluated, ...)
    config   dict: the resolved config (every key with the value used; no volume section;
             converted on first use)
    """

    __slots__ = ("hdr", "stats", "_config", "_tonemap", "_display")

    def __init__(self, hdr, stats, config, tonemap_settings):
        self.hdr, self.stats, self._config = hdr, stats, config
        self._tonemap, self._display = tonemap_settings, None

    @property
    def display(self):
        if self._display is None:
            self._display = tonemap(self.hdr, *self._tonemap)
        return self._display

    @property
    def config(self):
        if not isinstance(self._config, dict):
            self._config = self._config.to_python()
        return self._config

    def __iter__(self):
        return iter((self.hdr, self.display, self.stats, self.config))

    def __repr__(self):
        return "<ibatm.RenderResult %dx%d, render_ms %.1f>" % (self.hdr.shape[1], self.hdr.shape[0],
                                                             self.stats["render_ms"])


def _config_source(config):
    """(kind, source) for the extension: 0 a path, 1 YAML text, 2 a dict."""
    if isinstance(config, os.PathLike):
        return 0, os.fspath(config)
    if isinstance(config, str):
        is_path = "\n" not in config and (config.endswith((".yaml", ".yml")) or os.path.isfile(config))
        return (0, config) if is_path else (1, config)
    if isinstance(config, dict):
        return 2, config
    if config is None:
        return 2, {}
    raise TypeError("config must be a path, YAML text or a dict, got %r" % type(config).__name__)


def _overrides(overrides, kwargs):
    """The (dotted key, value) pairs: the dict first, then keyword arguments (__ = .)."""
    pairs = list((overrides or {}).items())
    pairs += [(key.replace("__", "."), value) for key, value in kwargs.items()]
    return pairs


def _load(path=None, *, data_root="", **keys):
    """A volume from a file (.raw, .nrrd/.nhdr, .vdb) or a built-in generator.

    The keyword arguments are the keys of a config's ``volume`` section: for a raw
    file ``dims=[x, y, z], type="uint8"``, and ``endian``, ``header_bytes``,
    ``spacing``, ``origin``, ``window``, ``grid`` (VDB); or ``generator="shepp_logan",
    size=64`` instead of a path. ``path`` may be ``data:NAME`` under the data root;
    a relative path starts at the current folder.
    """
    if path is not None:
        keys["path"] = os.fspath(path)
    return _ibatm.Volume._load(keys, os.fspath(data_root))


def _from_config(config, *, overrides=None, data_root="", **kwargs):
    """The ``volume`` section of a render config (a path, YAML text or a dict), with
    render()'s overrides; its relative paths start at the config file's folder."""
    kind, source = _config_source(config)
    return _ibatm.Volume._from_config(kind, source, _overrides(overrides, kwargs), os.fspath(data_root))


Volume = _ibatm.Volume
Volume.load = staticmethod(_load)
Volume.from_config = staticmethod(_from_config)
Volume.__module__ = "ibatm"


def render(config=None, volume=None, *, overrides=None, threads=0, data_root="", **kwargs):
    """Renders one config; returns RenderResult(hdr, display, stats, config).

    config     a path, YAML text or a dict (a render config, SPEC section 8)
    volume     an ibatm.Volume to render instead of the config's ``volume`` section,
               which is then ignored; it keeps its gradients, macro cells and bound
               measures for the next render (without one, each call loads the volume)
    overrides  {dotted key: value}, applied as ``--set`` (errors in them name "--set")
    threads    worker threads, 0 = every core (the image does not change)
    data_root  where ``data:`` paths point (default: IBATM_DATA, else ../shared/data)
    **kwargs   more overrides, ``__`` for each dot: ``camera__width=256``

    Measure plugins load as for ``ibatm render``: those of IBATM_PLUGIN_PATH, the
    config's ``plugins:`` list (relative to the config file; for a dict or text to the
    current folder; ``plugins=["lib.so"]`` sets it as any override does), and
    load_plugin's. A loaded plugin stays loaded for every later render.

    The GIL is released while rendering, so renders from several threads overlap.
    Nothing is written: the config's ``output`` section is checked and ignored.
    """
    kind, source = _config_source(config)
    return RenderResult(*_ibatm._render(kind, source, _overrides(overrides, kwargs), volume, threads,
                                        os.fspath(data_root)))


def render_batch(config=None, weights=(), volume=None, *, overrides=None, threads=0, data_root="", **kwargs):
    """Renders the config once per weight map in ``weights`` (each replaces
    compositing.weights, e.g. ``[{"max_intensity": 1}, {"max_gradient": 2}]``) through
    core's renderBatch, which walks the rays once for renders that differ only in
    their weights. Returns a list of RenderResult, in order; stats' render_ms is each
    render's share of its batch's time."""
    kind, source = _config_source(config)
    results = _ibatm._render_batch(kind, source, _overrides(overrides, kwargs), [dict(w) for w in weights],
                                   volume, threads, os.fspath(data_root))
    return [RenderResult(*r) for r in results]


def measures(plugins=()):
    """The registered importance measures: a list of dicts with name, description,
    needs (letters of s value, g gradient, d depth, p position), state and origin
    ("built-in", "python" or the plugin file). ``plugins`` are measure plugins to load
    first, as ``ibatm measures --plugin FILE`` (see load_plugin)."""
    for path in plugins:
        load_plugin(path)
    return _ibatm._measures()


def compare(reference, test, *, peak=0.0):
    """Every metric of `ibatm compare` of ``test`` against ``reference``: each a path
    (any image OpenImageIO reads) or an H x W (x C) array (float; uint8 as value / 255).
    Returns a dict: mse, rmse, max_abs_error, psnr (inf when identical), ssim, ms_ssim
    (None below 161 pixels), flip, the peak used and flip_error_map (H x W x 1).
    ``peak`` <= 0 means 1 for a display image, else the reference's maximum."""
    return _ibatm._compare(reference, test, float(peak))


def run(experiment, *, overrides=None, only="", jobs=1, data_root="", out_root="", force=False, plots=True,
        **kwargs):
    """Runs an experiment file as `ibatm run` does (results/<experiment>/ under
    out_root, default the repository's results/); overrides as render()'s, applied to
    every render. Returns a dict: out_dir, rendered, copied, skipped, failed, failures,
    notes."""
    return _ibatm._run(os.fspath(experiment), _overrides(overrides, kwargs), only, jobs, os.fspath(data_root),
                       os.fspath(out_root), force, plots)


def register_measure(cls):
    """Registers a measure written in Python, for prototyping (the slow path).

        class PyMaxIntensity:
            name = "py_max_intensity"        # the YAML key of compositing.weights
            needs = "s"                      # what it reads: s value, g gradient, d depth, p position
            description = "max_intensity, in numpy"
            def first(self, seg, state):     # optional: the ray's first sample (its delta is 0)
                state[0] = seg.s[0]
            def step(self, seg, state):      # every later sample of a segment: return their deltas
                run = np.maximum.accumulate(np.concatenate((state[:1], seg.s)))
                state[0] = run[-1]
                return np.maximum(0, seg.s - run[:-1])
        ibatm.register_measure(PyMaxIntensity)

    seg is an ibatm.Segment (numpy arrays s, g, d, x, y, z of up to 64 samples, float32 on
    the fast path and float64 on the reference path; first, the index on the ray of the
    arrays' first sample); state is the ray's 4 numbers, carried across its segments.
    Parameters under compositing.measures.<name> are passed to the constructor as keyword
    arguments. Each segment takes the GIL: a render with a Python measure is hundreds of
    times slower than with a built-in and uses one core at a time. An exception in first
    or step stops the measure and is raised by render(). Registering a name again replaces
    the class (a notebook cell run twice)."""
    _ibatm.register_measure(cls)
