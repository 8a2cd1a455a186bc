"""texbake: bake JSON texture graphs to numpy arrays and image files.

The command line's library, in process: ``bake`` returns each output's
linear values as a float32 array of shape (H, W, C) with nothing written,
``render`` writes the files ``texbake render`` writes (the same bytes),
``probe``, ``nodes`` and ``diff`` return what ``texbake probe``,
``texbake nodes --json`` and ``texbake diff --json`` print. Every texbake
error is raised as :class:`texbake.Error`. docs/python.md has examples.
"""

from __future__ import annotations

import json as _json
import math as _math
import os as _os
import re as _re
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

from . import _texbake

__all__ = ["Error", "Outputs", "bake", "render", "probe", "nodes", "diff", "import_pbrt", "limits", "set_limit",
           "__version__"]

__version__: str = _texbake.version()

GraphLike = Union[Mapping[str, Any], str, "_os.PathLike[str]"]


class Error(Exception):
    """A texbake error: the graph, a file it names, or an option's value.

    ``str(e)`` is the command line's message without ``texbake: error:`` (an option named
    by its keyword, where the command line writes its flag);
    ``where`` is the JSON Pointer into the graph (``"/nodes/checks/aamode"``),
    ``"LINE:COLUMN"`` for a JSON syntax error, or the keyword (``"region"``);
    ``file`` is the graph file or image the error is in (None for a graph
    given as a dict or JSON text); ``message`` is what went wrong.
    """

    def __init__(self, text: str, where: str = "", message: str = "") -> None:
        super().__init__(text)
        self.message: str = message or text
        self.file: Optional[str] = None
        self.where: str = where
        m = _re.match(r"^(.*?): (/.*)$", where)
        syntax = _re.match(r"^(.*):(\d+):(\d+)$", where)
        if m:
            self.file, self.where = m.group(1), m.group(2)
        elif syntax:
            self.file, self.where = syntax.group(1), syntax.group(2) + ":" + syntax.group(3)
        if self.file == _TEXT_NAME:
            self.file = None


_texbake._set_error_class(Error)

_TEXT_NAME = "<graph>"


class Outputs(Dict[str, Any]):
    """bake()'s result: output file name → float32 array (H, W, C).

    ``channels`` maps each file name to its channels' names, in the arrays'
    order (``["R", "G", "B"]``, ``["Y"]``, ``["albedo.R", …]``).
    """

    channels: Dict[str, List[str]]


def _source(graph: GraphLike) -> Tuple[str, str, str, str, Dict[str, Any]]:
    """(text, path, name, dir, arrays) for _texbake: a dict is dumped to JSON
    with its numpy arrays (an image node's "array") replaced by names."""
    if isinstance(graph, Mapping):
        arrays: Dict[str, Any] = {}

        def strip(value: Any, pointer: str) -> Any:
            if isinstance(value, Mapping):
                out = {}
                for k, v in value.items():
                    if not isinstance(k, str):
                        raise TypeError(f"graph{pointer}: keys are strings, got {k!r}")
                    if k == "array" and not isinstance(v, str) and hasattr(v, "__array_interface__"):
                        name = pointer + "/array"
                        arrays[name] = v
                        out[k] = name
                    else:
                        out[k] = strip(v, pointer + "/" + k)
                return out
            if isinstance(value, (list, tuple)):
                return [strip(v, f"{pointer}/{i}") for i, v in enumerate(value)]
            if hasattr(value, "tolist") and not isinstance(value, (str, bytes)):  # numpy scalars and vectors
                return value.tolist()
            return value

        try:
            text = _json.dumps(strip(graph, ""), allow_nan=False)
        except ValueError as e:  # NaN or infinity: JSON has no such numbers
            raise ValueError(f"graph: {e}") from None
        return text, "", _TEXT_NAME, _os.getcwd(), arrays
    if isinstance(graph, _os.PathLike):
        return "", _os.fspath(graph), "", "", {}
    if isinstance(graph, str):
        if graph.lstrip().startswith("{"):
            return graph, "", _TEXT_NAME, _os.getcwd(), {}
        return "", graph, "", "", {}
    raise TypeError(f"graph: expected a dict, JSON text or a path, got {type(graph).__name__}")


def _sets(set: Optional[Union[Mapping[str, Any], Sequence[str]]]) -> List[str]:
    """{"NODE.PARAM": value} or ["NODE.PARAM=JSON", ...] as --set assignments."""
    if set is None:
        return []
    if isinstance(set, Mapping):
        out = []
        for k, v in set.items():
            if not isinstance(k, str):
                raise TypeError(f"set: keys are \"NODE.PARAM\" strings, got {k!r}")
            if hasattr(v, "tolist"):
                v = v.tolist()
            out.append(k + "=" + _json.dumps(v, allow_nan=False))
        return out
    if isinstance(set, str):
        raise TypeError("set: expected a dict of \"NODE.PARAM\": value or a list of \"NODE.PARAM=JSON\", got a str")
    out = list(set)
    for s in out:
        if not isinstance(s, str):
            raise TypeError(f"set: expected \"NODE.PARAM=JSON\" strings, got {s!r}")
    return out


def _ints(value: Any, count: int, what: str, shape: str) -> Tuple[int, ...]:
    """`value` as `count` ints (a tuple, list or numpy vector), else TypeError."""
    try:
        items = tuple(value)
    except TypeError:
        raise TypeError(f"{what}: expected {shape}, got {value!r}") from None
    if len(items) != count or not all(isinstance(x, int) and not isinstance(x, bool) for x in items):
        raise TypeError(f"{what}: expected {shape} as {count} ints, got {value!r}")
    return items


def _res(res: Optional[Union[str, Tuple[int, int]]]) -> Optional[str]:
    if res is None:
        return None
    if isinstance(res, str):
        if not _re.fullmatch(r"[1-9][0-9]*x[1-9][0-9]*", res):
            raise ValueError(f"res: expected \"WxH\" or (width, height) with positive integers, got {res!r}")
        return res
    w, h = _ints(res, 2, "res", "\"WxH\" or (width, height)")
    if w <= 0 or h <= 0:
        raise ValueError(f"res: width and height must be positive, got {res!r}")
    return f"{w}x{h}"


def _region(region: Optional[Sequence[int]]) -> Optional[str]:
    if region is None:
        return None
    if isinstance(region, str):
        raise TypeError(f"region: expected (x0, y0, x1, y1), got a str")
    x0, y0, x1, y1 = _ints(region, 4, "region", "(x0, y0, x1, y1)")
    if not (0 <= x0 < x1 and 0 <= y0 < y1):
        raise ValueError(f"region: expected 0 <= x0 < x1 and 0 <= y0 < y1, got {region!r}")
    return f"{x0},{y0},{x1},{y1}"


def _options(res: Any, node: Optional[str], threads: int, reference: bool, spp: int, region: Any,
             outdir: Any = None) -> Dict[str, Any]:
    if not isinstance(threads, int) or isinstance(threads, bool):
        raise TypeError(f"threads: expected an int, got {threads!r}")
    if not 0 <= threads <= 1024:
        raise ValueError(f"threads: expected 0 (all cores) to 1024, got {threads}")
    if not isinstance(spp, int) or isinstance(spp, bool):
        raise TypeError(f"spp: expected an int, got {spp!r}")
    if not 1 <= spp <= 65536:
        raise ValueError(f"spp: expected 1 to 65536, got {spp}")
    if node is not None and not isinstance(node, str):
        raise TypeError(f"node: expected a node's name, got {node!r}")
    return {"res": _res(res), "node": node, "threads": threads, "reference": bool(reference), "spp": spp,
            "region": _region(region), "outdir": None if outdir is None else _os.fspath(outdir)}


def bake(graph: GraphLike, *, res: Optional[Union[str, Tuple[int, int]]] = None, node: Optional[str] = None,
         set: Optional[Union[Mapping[str, Any], Sequence[str]]] = None, threads: int = 0, reference: bool = False,
         spp: int = 64, region: Optional[Sequence[int]] = None) -> Outputs:
    """Bakes every output of ``graph`` (or only ``node``) and returns the values.

    ``graph`` is a dict (an image node may hold a numpy array in ``"array"``),
    JSON text, or a path. The result maps each output's file name (for
    ``node``, the file ``texbake render --node`` would write) to a float32
    array of shape (H, W, C): the linear values the output receives before
    its dtype conversion, bit for bit what ``texbake render --format exr
    --dtype float --encoding linear`` stores. No file is written. ``set``
    takes ``{"NODE.PARAM": value}`` or ``["NODE.PARAM=JSON"]`` (``--set``);
    ``res``, ``threads``, ``reference``, ``spp`` and ``region`` are render's
    options. Raises :class:`Error` for every texbake error.
    """
    text, path, name, folder, arrays = _source(graph)
    opts = _options(res, node, threads, reference, spp, region)
    baked = _texbake.bake(text, path, name, folder, _sets(set), arrays, opts)
    out = Outputs()
    out.channels = {}
    for file, array, channels in baked:
        out[file] = array
        out.channels[file] = list(channels)
    return out


def render(graph: GraphLike, outdir: Optional[Union[str, "_os.PathLike[str]"]] = None, *,
           res: Optional[Union[str, Tuple[int, int]]] = None, node: Optional[str] = None,
           set: Optional[Union[Mapping[str, Any], Sequence[str]]] = None, threads: int = 0, reference: bool = False,
           spp: int = 64, region: Optional[Sequence[int]] = None) -> List[str]:
    """Writes ``graph``'s outputs as ``texbake render`` does (the same bytes,
    the same checks: outputs stay under the graph's folder or ``outdir``) and
    returns the paths written. A graph given as a dict or text writes under
    ``outdir`` or else the current folder."""
    text, path, name, folder, arrays = _source(graph)
    opts = _options(res, node, threads, reference, spp, region, outdir)
    return _texbake.render(text, path, name, folder, _sets(set), arrays, opts)


def probe(graph: GraphLike, node: Optional[str] = None, pixel: Optional[Tuple[int, int]] = None, *,
          uv: Optional[Tuple[float, float]] = None, res: Optional[Union[str, Tuple[int, int]]] = None,
          set: Optional[Union[Mapping[str, Any], Sequence[str]]] = None) -> Dict[str, Any]:
    """One sample exactly as a bake evaluates it, with its differential
    geometry: the dict ``texbake probe`` prints (as JSON). Give ``pixel`` (x, y)
    or, without a camera, ``uv`` (u, v)."""
    if (pixel is None) == (uv is None):
        raise TypeError("probe: give pixel=(x, y) or uv=(u, v)")
    pixel_text = uv_text = ""
    if pixel is not None:
        x, y = _ints(pixel, 2, "pixel", "(x, y)")
        pixel_text = f"{x},{y}"
    else:
        try:
            u, v = (float(c) for c in uv)  # type: ignore[union-attr]
        except (TypeError, ValueError):
            raise TypeError(f"uv: expected (u, v), got {uv!r}") from None
        if not (_math.isfinite(u) and _math.isfinite(v)):
            raise ValueError(f"uv: expected finite numbers, got {uv!r}")
        uv_text = f"{u!r},{v!r}"
    text, path, name, folder, arrays = _source(graph)
    r = _res(res) or ""
    return _json.loads(_texbake.probe(text, path, name, folder, _sets(set), arrays, node or "", pixel_text, uv_text, r))


def nodes() -> List[Dict[str, Any]]:
    """The registry as data: every mapping kind and node type with its
    description and parameters (kind, default, range, choices), as
    ``texbake nodes --json``."""
    return _json.loads(_texbake.nodes())


def diff(a: Union[str, "_os.PathLike[str]"], b: Union[str, "_os.PathLike[str]"], *, fail: float = 1e-6,
         failpercent: float = 0.0, hardfail: float = _math.inf, warn: float = 1e-6, warnpercent: float = 0.0,
         hardwarn: float = _math.inf, allowfailures: int = 0) -> Dict[str, Any]:
    """idiff's comparison of two image files: the dict ``texbake diff --json``
    prints, its ``"result"`` PASS, WARNING, FAILURE or "size mismatch" and
    ``"exit"`` the command's exit status. Raises :class:`Error` for a file
    that cannot be read."""
    if not isinstance(allowfailures, int) or allowfailures < 0:
        raise ValueError(f"allowfailures: expected a count >= 0, got {allowfailures!r}")
    return _json.loads(_texbake.diff(_os.fspath(a), _os.fspath(b), float(fail), float(failpercent), float(hardfail),
                                     float(warn), float(warnpercent), float(hardwarn), allowfailures))


def import_pbrt(scene: Union[str, "_os.PathLike[str]"], *, materials: Optional[Sequence[str]] = None,
                all: bool = False, res: Optional[Union[str, Tuple[int, int]]] = None,
                pbrt_version: int = 0) -> Dict[str, Any]:
    """A pbrt-v3/v4 scene's material textures as a graph dict, as
    ``texbake import-pbrt SCENE`` prints it (image names relative to the
    current folder, where :func:`bake` reads a dict's from). ``materials``
    selects materials, ``all`` adds the textures no material uses,
    ``pbrt_version`` 3 or 4 forces whose semantics (0: detected)."""
    if pbrt_version not in (0, 3, 4):
        raise ValueError(f"pbrt_version: expected 3, 4 or 0 (detect), got {pbrt_version!r}")
    if isinstance(materials, str):
        raise TypeError("materials: expected a list of material names, got a str")
    size = _res(res) or "512x512"
    w, h = (int(x) for x in size.split("x"))
    return _json.loads(_texbake.import_pbrt(_os.fspath(scene), list(materials or []), bool(all), w, h, pbrt_version),
                       object_pairs_hook=dict)


def limits() -> Dict[str, int]:
    """The process's limits (docs/limits.md), by their --limit names."""
    return _texbake.limits()


def set_limit(assignment: str) -> None:
    """Changes one of the process's limits, as ``--limit NAME=N`` does for
    a command (``"nodes=1000"``); every later call in the process uses it."""
    _texbake.set_limit(assignment)
