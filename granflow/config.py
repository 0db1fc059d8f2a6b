"""Run configurations: the keys of ``granflow run`` flags and of a scene TOML file.

Keys (TOML names; the flags spell ``_`` as ``-``), defaults = the built-in scene:

=============== =========== =====================================================
shape           "dumbbell"  "dumbbell" (two fused disks) or "disk"
aspect          1.0         L/D of the dumbbell (ignored for disks)
n               216         number of bodies
area_fraction   0.5         N A_body / box area
restitution     0.8         normal coefficient of restitution e, in (0, 1]
shear_rate      1.0         Lees-Edwards shear rate (1 / tau); 0 = periodic box
strain          20.0        strain to measure (time x shear rate; time if unsheared)
equilibrate     "auto"      "auto" or a strain run before measuring
sample_every    0.1         strain between samples
seed            1           seed of the initial state
out             (none)      HDF5 run file to write
target_error    (none)      "S=0.005,T=0.01" or a TOML table {S = 0.005, T = 0.01}
=============== =========== =====================================================
"""

import math
import tomllib

from .errors import ParameterError

DEFAULTS = {"shape": "dumbbell", "aspect": 1.0, "n": 216, "area_fraction": 0.5,
            "restitution": 0.8, "shear_rate": 1.0, "strain": 20.0, "equilibrate": "auto",
            "sample_every": 0.1, "seed": 1, "out": None, "target_error": None}
SCENE_KEYS = ("shape", "aspect", "n", "area_fraction", "restitution", "shear_rate")
SHAPES = ("dumbbell", "disk")


def read_toml(path):
    """The keys of a scene TOML file (ParameterError for unreadable files or unknown
    keys; values are checked by ``merged``)."""
    try:
        with open(path, "rb") as f:
            data = tomllib.load(f)
    except FileNotFoundError:
        raise ParameterError(f"{path}: no such file") from None
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise ParameterError(f"{path} is not a readable TOML file ({exc})") from None
    unknown = sorted(set(data) - set(DEFAULTS))
    if unknown:
        raise ParameterError(f"{path}: unknown key(s) {', '.join(unknown)}; known: "
                             f"{', '.join(DEFAULTS)}")
    return data


def parse_target(text):
    """{"S": 0.005, "T": 0.01} from "S=0.005,T=0.01" (a dict is returned checked)."""
    if text is None or isinstance(text, dict):
        items = (text or {}).items()
    else:
        items = []
        for part in str(text).split(","):
            name, eq, value = part.partition("=")
            if not eq or not name.strip():
                raise ParameterError(f"target error {part!r} is not NAME=ERROR (for "
                                     "example S=0.005,T=0.01)")
            items.append((name.strip(), value.strip()))
    out = {}
    for name, value in items:
        try:
            out[name] = float(value)
        except (TypeError, ValueError):
            raise ParameterError(f"target error of {name} must be a number, got "
                                 f"{value!r}") from None
    return out or None


def _number(key, value, kind=float):
    if isinstance(value, bool):
        raise ParameterError(f"{key} must be a number, got {value!r}")
    try:
        x = kind(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{key} must be {'an integer' if kind is int else 'a number'},"
                             f" got {value!r}") from None
    if kind is int and x != value and not isinstance(value, str):
        raise ParameterError(f"{key} must be an integer, got {value!r}")
    if kind is float and not math.isfinite(x):
        raise ParameterError(f"{key} must be finite, got {value!r}")
    return x


def merged(*layers):
    """DEFAULTS overridden by each layer in turn (None values do not override), with
    types checked: a complete configuration."""
    cfg = dict(DEFAULTS)
    for layer in layers:
        cfg.update({k: v for k, v in layer.items() if v is not None})
    if cfg["shape"] not in SHAPES:
        raise ParameterError(f"shape must be one of {', '.join(SHAPES)}, got "
                             f"{cfg['shape']!r}")
    for key in ("aspect", "area_fraction", "restitution", "shear_rate", "strain",
                "sample_every"):
        cfg[key] = _number(key, cfg[key])
    for key in ("n", "seed"):
        cfg[key] = _number(key, cfg[key], int)
    if cfg["equilibrate"] != "auto":
        try:
            cfg["equilibrate"] = _number("equilibrate", cfg["equilibrate"])
        except ParameterError:
            raise ParameterError(f"equilibrate must be 'auto' or a strain, got "
                                 f"{cfg['equilibrate']!r}") from None
    cfg["target_error"] = parse_target(cfg["target_error"])
    return cfg


def build_scene(cfg):
    """The Scene of a configuration (``shear_rate`` 0: a periodic box)."""
    from .boundaries import LeesEdwards, Periodic
    from .rules import NormalRestitution
    from .scene import Scene
    from .shapes import Disk, FusedDisks

    shape = Disk() if cfg["shape"] == "disk" else FusedDisks.dumbbell(cfg["aspect"])
    boundary = LeesEdwards(cfg["shear_rate"]) if cfg["shear_rate"] else Periodic()
    return Scene(shape, NormalRestitution(cfg["restitution"]), boundary)


def scene_mismatch(cfg, given, scene, n, area_fraction):
    """Why the scene keys in ``given`` (those the user set) disagree with a stored
    run (its Scene, number of bodies and area fraction), or None if they agree."""
    keys = [k for k in SCENE_KEYS if given.get(k) is not None]
    if not keys:
        return None
    want = build_scene(cfg)
    parts = {"shape": ("shape", "aspect"), "rule": ("restitution",),
             "boundary": ("shear_rate",)}
    for part, part_keys in parts.items():
        mine, theirs = getattr(want, part).to_dict(), getattr(scene, part).to_dict()
        if any(k in keys for k in part_keys) and mine != theirs:
            return f"its {part} is {theirs}, not {mine}"
    if "n" in keys and cfg["n"] != n:
        return f"it has n = {n}, not {cfg['n']}"
    if "area_fraction" in keys and not math.isclose(cfg["area_fraction"], area_fraction,
                                                    rel_tol=1e-9):
        return f"its area fraction is {area_fraction:.6g}, not {cfg['area_fraction']:.6g}"
    return None
