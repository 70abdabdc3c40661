"""numba compilation of the pure per-step math: one source, two runtimes.

Functions decorated with :func:`jit` are written in the subset of numpy that numba compiles.
They are compiled (and cached on disk) by default; with ``LBCL_MJ_NO_JIT=1`` in the
environment they run as plain Python on numpy — the interpreted reference the compiled run is
tested against (``tests/test_step.py``) — all but the elementary functions of
:func:`primitive`, compiled in both runtimes as numpy's own are. numba is a required dependency
either way.

Cache folder, chosen here before numba is imported: ``NUMBA_CACHE_DIR`` if set, else
``lbcl_mj/__pycache__/numba`` beside the sources, or, when the package folder is not writable
(a system-wide install), ``$XDG_CACHE_HOME/lbcl_mj/numba`` (default ``~/.cache/lbcl_mj/numba``)
— and in it a subfolder ``src-<hash>`` named by the SHA-256 of the compiled code's sources
(:func:`compiled_modules`): every module that defines a compiled function, and every module of
the package those import, transitively. numba keys a cached function on its own file only;
the control step inlines helpers from a dozen modules, so an edit of one of them would
otherwise run the stale compiled step. An edit of a compiled module (or of one it imports)
means one new compile; an edit anywhere else — a report, a study, the CLI — compiles nothing.
Old ``src-*`` folders can be deleted.
"""

from __future__ import annotations

import hashlib
import os
import pickle
import re
import sys
import threading
import time
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent


# a decorator that compiles what follows (numba's own, or ours below)
_COMPILES = re.compile(
    r"^\s*@(?:\w+\.)*(?:jit|entry|primitive|njit|cfunc|intrinsic|overload|register)\b", re.M
)
_FROM = re.compile(r"^\s*from\s+(\.*)([\w.]*)\s+import\s+(\([^)]*\)|[^\n]*)", re.M)
_IMPORT = re.compile(r"^\s*import\s+([\w., ]+)", re.M)


def _module_name(rel: Path) -> str:
    parts = list(rel.with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(["lbcl_mj", *parts])


def _imports(name: str, rel: Path, text: str, known) -> set[str]:
    """The package's modules that ``text`` (module ``name``) imports by name: ``from X import
    a`` names X and, when it is a module, X.a — not the packages on the way, whose code sets
    no global of X (a line that only looks like an import, in a docstring, errs on the safe
    side)."""
    pkg = name if rel.name == "__init__.py" else name.rpartition(".")[0]
    out: set[str] = set()
    for dots, module, names in _FROM.findall(text):
        if dots:
            parts = pkg.split(".")
            parts = parts[: len(parts) - len(dots) + 1]
            module = ".".join([*parts, module] if module else parts)
        out.add(module)
        out.update(f"{module}.{n}" for n in re.findall(r"\b(\w+)\b(?:\s+as\s+\w+)?", names))
    for names in _IMPORT.findall(text):
        out.update(n.split()[0] for n in names.split(",") if n.strip())
    return out & known


def compiled_modules(package: Path = PACKAGE_DIR) -> dict[str, tuple[Path, bytes]]:
    """The compiled code's sources: module name → (path relative to ``package``, bytes) of
    every module with a compiled function (a decorator of :data:`_COMPILES`) and of every
    package module those import, transitively — the globals numba freezes into compiled code
    and the helpers it inlines can come from nowhere else."""
    texts = {}
    for path in sorted(package.rglob("*.py")):
        rel = path.relative_to(package)
        if rel.parts[0] != "_shipped":
            texts[_module_name(rel)] = (rel, path.read_bytes())
    known = texts.keys()
    graph, todo = {}, []
    for name, (rel, raw) in texts.items():
        text = raw.decode("utf-8", "replace")
        graph[name] = _imports(name, rel, text, known)
        if _COMPILES.search(text):
            todo.append(name)
    closure: set[str] = set()
    while todo:
        name = todo.pop()
        if name not in closure:
            closure.add(name)
            todo += graph[name]
    return {name: texts[name] for name in sorted(closure)}


def source_hash(package: Path = PACKAGE_DIR) -> str:
    """SHA-256 (16 hex digits) of the compiled code's sources (:func:`compiled_modules`), by
    relative path."""
    h = hashlib.sha256()
    for rel, raw in compiled_modules(package).values():
        h.update(str(rel).encode() + b"\0" + raw + b"\0")
    return h.hexdigest()[:16]


def cache_dir(package_writable: bool, env: Mapping[str, str], sources: str) -> str:
    """The ``NUMBA_CACHE_DIR`` to set: the base folder (module docstring) / ``src-<sources>``;
    unchanged when it already is one (a child process of ours)."""
    leaf = f"src-{sources}"
    given = env.get("NUMBA_CACHE_DIR")
    if given and Path(given).name == leaf:
        return given
    if given:
        base = Path(given)
    elif package_writable:
        base = PACKAGE_DIR / "__pycache__" / "numba"
    else:
        home = env.get("XDG_CACHE_HOME") or str(Path(env.get("HOME", "~")).expanduser() / ".cache")
        base = Path(home) / "lbcl_mj" / "numba"
    return str(base / leaf)


os.environ["NUMBA_CACHE_DIR"] = cache_dir(
    os.access(PACKAGE_DIR, os.W_OK), os.environ, source_hash()
)

import numba  # noqa: E402  (after the cache folder is chosen)
import numba.core.caching  # noqa: E402
import numba.experimental.structref  # noqa: E402
import numba.extending  # noqa: E402

ENABLED = os.environ.get("LBCL_MJ_NO_JIT", "") != "1"

if ENABLED:
    # numba's linear algebra calls scipy's BLAS/LAPACK; load it now so that the simulation's
    # threadpool_limits (one BLAS thread: the matrices are tiny) covers it too.
    import scipy.linalg.cython_blas
    import scipy.linalg.cython_lapack  # noqa: F401


def jit(fn=None, **options):
    """``numba.njit(cache=True, nogil=True, inline="always")`` when :data:`ENABLED`, else the
    function unchanged.

    Inlined at numba's IR level into the compiled caller by default: numba links every
    compiled callee into its caller and runs LLVM's full optimisation again on the linked
    module, so a helper five calls deep was optimised five times. Inlined, the control step is
    typed and optimised once, as one function (docs/speed.md). A function called from Python
    still compiles and caches on its own. Entry points — the functions the loop and the
    scoring call from Python — are :func:`entry`; the network's two loops, called from three
    compiled sites, are ``jit(inline="never")``: inlined they would be typed and optimised
    three times. Compiled code never holds the GIL (``nogil``): the oracle fits its starts on
    threads.
    """

    def wrap(f):
        opts = {"cache": True, "nogil": True, "inline": "always", **options}
        return numba.njit(**opts)(f) if ENABLED else f

    return wrap(fn) if fn is not None else wrap


def primitive(fn):
    """An elementary function of floats, compiled in both runtimes — numba's IEEE arithmetic
    as numpy's ufuncs are compiled C: the interpreted run (``LBCL_MJ_NO_JIT=1``) calls it as it
    calls ``np.exp``, and compiled code inlines it. For the network kernel's exp, whose fused
    multiply-adds plain Python has no operator for (network/kernel.py); its accuracy and
    rounding are tested on their own (tests/test_linalg.py)."""
    return numba.njit(cache=True, nogil=True, inline="always")(fn)


def entry(fn):
    """A compiled function called from Python (compiled, optimised and cached on its own)."""
    return jit(fn, inline="never")


class Bundle(numba.experimental.structref.StructRefProxy):
    """A NamedTuple's fields as one numba structref (:func:`bundle`)."""


@numba.experimental.structref.register
class BundleType(numba.types.StructRef):
    """The numba type of a :class:`Bundle`: its fields' names and types, those of the
    NamedTuple it was made from."""

    def preprocess_fields(self, fields):
        return tuple((name, numba.types.unliteral(typ)) for name, typ in fields)


numba.experimental.structref.define_boxing(BundleType, Bundle)


def _pack(t):
    """The NamedTuple ``t`` as a :class:`Bundle` (compiled code only: :func:`bundle`)."""
    raise NotImplementedError


@numba.extending.overload(_pack)
def _pack_overload(t):
    """At compile time, for the NamedTuple type of ``t``: the structref type of its fields and
    a function that sets them one by one — written out as source, since compiled code has no
    loop over a tuple's named fields."""
    bundle_type = BundleType(list(zip(t.fields, t.types, strict=True)))
    lines = ["def impl(t):", "    b = new(bundle_type)"]
    lines += [f"    b.{name} = t.{name}" for name in t.fields] + ["    return b"]
    scope = {"new": numba.experimental.structref.new, "bundle_type": bundle_type}
    exec("\n".join(lines), scope)
    return scope["impl"]


@entry
def _packed(t):
    return _pack(t)


def bundle(args):
    """The NamedTuple ``args`` — the arguments of a compiled entry point called once per step —
    as one object: a numba structref holding the same arrays (no copy: compiled code writes
    them, Python reads them as before). numba unboxes an argument at every call, an array at a
    time; a structref is one object however many arrays it holds, and the control step's 50-odd
    arrays unboxed one by one cost a few per cent of the step (docs/decisions.md). Compiled
    once for the types of ``args`` (one small cached function); fields read in compiled code as
    ``args.name``, as they are on the NamedTuple itself — ``args`` unchanged when not
    compiled."""
    return _packed(args) if ENABLED else args


def specialized(fn, *args):
    """``fn`` compiled for the types of ``args`` (loaded from the cache when there), callable
    without numba's per-call type dispatch: ``Dispatcher.compile`` returns the compiled
    overload's entry point. The loop calls the control step 10 000 times per run with ≈ 50
    argument objects, whose typing would cost more than the driver itself (docs/speed.md).
    ``fn`` itself when not compiled."""
    if not ENABLED:
        return fn
    entry = fn.compile(tuple(numba.typeof(a) for a in args))
    return entry if callable(entry) else fn


DAMAGED = (pickle.UnpicklingError, EOFError, ValueError, OSError)  # what a bad entry raises
_load_overload = numba.core.caching.Cache.load_overload
_RECOMPILED: set[str] = set()  # the functions whose damaged entries were said


def _load_or_recompile(self, sig, target_context):
    """numba's cache load, for every compiled function of the process (dispatchers and the
    passive-force cfunc alike): an entry that does not load — a truncated or corrupt file —
    is said in one line and forgotten, and numba compiles the function again and writes a
    fresh entry; never a lost command."""
    try:
        return _load_overload(self, sig, target_context)
    except DAMAGED as exc:
        name = getattr(self._py_func, "__qualname__", self._name)
        if name not in _RECOMPILED:  # one line per function, however many signatures
            _RECOMPILED.add(name)
            print(
                f"lbcl-mj: warning: numba's cache entry for {name} does not load "
                f"({type(exc).__name__}): compiling it again",
                file=sys.stderr,
            )
        self.flush()  # forget the damaged index; the compile that follows writes a new one
        return None


numba.core.caching.Cache.load_overload = _load_or_recompile


ANNOUNCE_AFTER = 1.5  # [s] longer than a load from numba's cache: it is compiling
FIRST_COMPILE = 75  # [s] what the announcement says of the first compile (docs/speed.md)
_depth = 0  # nesting of :func:`compiling` blocks: only the outermost announces


def _announce() -> None:
    print(
        f"lbcl-mj: compiling, once, ≈ {FIRST_COMPILE} s (numba; the result is cached and "
        "later runs start at once) …",
        file=sys.stderr,
        flush=True,
    )


@contextmanager
def compiling() -> Iterator[dict[str, float]]:
    """A block that compiles or loads compiled code; if it lasts longer than a cache load it
    is compiling, and stderr says so (once, from the outermost block) and how long it took.
    Yields a dict whose ``"s"`` holds the block's duration [s] when it ends."""
    global _depth
    out = {"s": 0.0}
    outer = ENABLED and _depth == 0
    timer = threading.Timer(ANNOUNCE_AFTER, _announce) if outer else None
    if timer:
        timer.daemon = True
        timer.start()
    _depth += 1
    t0 = time.perf_counter()
    try:
        yield out
    finally:
        _depth -= 1
        out["s"] = time.perf_counter() - t0
        if timer:
            timer.cancel()
            if out["s"] > ANNOUNCE_AFTER:
                print(f"lbcl-mj: compiled in {out['s']:.0f} s", file=sys.stderr, flush=True)
