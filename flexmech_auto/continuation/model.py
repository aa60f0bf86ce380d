"""A catalog model ready to run, and the model cache that makes a warm call SymPy-free.

`prepare_model(name)` derives the mechanism's equations and renders its C file once;
the result (`Model`) is kept in-process and on disk: the derivation's card (layout,
parameter table, C file and its hash, the elastic modes' frequencies) by the catalog recipe and the generator's sources,
the executable by content (`runner.build_executable`).  The executable is built, and
AUTO found, on the first use of `Model.executable`: a call checks its arguments against
the model's parameter table first, so that a bad argument is the first thing reported,
on a machine without AUTO too.
"""

from __future__ import annotations

import hashlib
import os
import pickle
import threading
from dataclasses import dataclass, field
from pathlib import Path

from ..atomic import write_atomic, write_text_atomic
from ..catalog import CatalogEntry, catalog_entry
from ..codegen.layout import ModelLayout
from ..codegen.modal import ModalFrequencies
from ..codegen.support import CSRC, csrc_sources
from ..parameters import ParameterTable
from ..runner import AutoInstall, build_executable


@dataclass(frozen=True)
class Model:
    """A catalog model ready to run: its equations' layout, its parameters and its AUTO
    executable.  Plain data: a warm call gets it from the model cache without SymPy."""

    name: str
    entry: CatalogEntry
    parameters: ParameterTable
    layout: ModelLayout
    source: Path
    content_hash: str
    description: str = ""
    modal: ModalFrequencies | None = None
    # where the executable is built, and with which AUTO (None: found on first use)
    exe_dir: Path | None = field(default=None, repr=False, compare=False)
    install: AutoInstall | None = field(default=None, repr=False, compare=False)
    _built: Path | None = field(default=None, init=False, repr=False, compare=False)

    @property
    def executable(self) -> Path:
        """The model's AUTO executable, built on first use (AUTO found then, when the
        model was prepared without an install).  Raises `runner.AutoNotFoundError` or
        `runner.AutoBuildError`."""
        if self._built is None or not self._built.is_file():
            with _BUILD_LOCK:                 # threads of one call share the build
                if self._built is None or not self._built.is_file():
                    install = self.install or AutoInstall.locate()
                    exe = build_executable(self.source, install, self.exe_dir, extra_sources=csrc_sources(),
                                           include_dirs=[CSRC])
                    object.__setattr__(self, "_built", exe)
        return self._built

    def modal_rates(self, params) -> tuple[float, ...]:
        """``r_k`` of every elastic mode at the parameter values `params`, ascending:
        mode k turns its multipliers by ``2 pi r_k / V`` per crank turn and resonates at
        ``V = r_k / n`` (`codegen.modal`); empty where unknown."""
        return self.modal.rates(params) if self.modal is not None else ()

    @property
    def conventions(self) -> str:
        """What events.json records of the model: the catalog's description, and the
        mechanism's own where it adds to it (a user's mechanism)."""
        own = self.description.strip()
        spec = self.entry.spec.description
        return spec if not own or own in spec else f"{spec}\n{own}"

    @property
    def continuation(self) -> str:
        """The parameter curves are swept in (the crank speed V)."""
        return self.entry.continuation

    @property
    def homotopy(self) -> str:
        """The parameter carried from its trivial value to the requested one (R1)."""
        return self.entry.homotopy

    @property
    def amplitude(self) -> str:
        """The name of the orbit's measure on the curves (``max |gamma|``)."""
        return self.layout.amplitude_name


@dataclass(frozen=True)
class _Card:
    """What deriving a model gives, kept in the model cache (``cards/``): the layout, the
    parameter table, the generated C file with its content hash, and the mechanism's
    description."""

    layout: ModelLayout
    parameters: ParameterTable
    source: Path
    content_hash: str
    description: str = ""
    modal: ModalFrequencies | None = None


_MODEL_CACHE: dict[tuple, Model] = {}
_BUILD_LOCK = threading.Lock()
# The package files that decide a generated model: a change to any of them derives anew.
_GENERATOR_FILES = ("parameters.py", "eom.py", "catalog.py", "mechanisms/*.py", "codegen/*.py",
                    "codegen/templates/*.in")


def cache_root() -> Path:
    """The model cache: ``$FLEXMECH_CACHE``, else the user's cache directory
    (``$XDG_CACHE_HOME/flexmech_auto``, else ``~/.cache/flexmech_auto``)."""
    if os.environ.get("FLEXMECH_CACHE"):
        return Path(os.environ["FLEXMECH_CACHE"])
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "flexmech_auto"


def _generator_fingerprint() -> str:
    """Hash of the package sources that generate models (`_GENERATOR_FILES`)."""
    root = Path(__file__).resolve().parent.parent
    h = hashlib.sha256()
    for pattern in _GENERATOR_FILES:
        for f in sorted(root.glob(pattern)):
            h.update(f.relative_to(root).as_posix().encode() + b"\0" + f.read_bytes())
    return h.hexdigest()[:16]


def _derive(entry: CatalogEntry, name: str, cache: Path) -> _Card:
    """Build the mechanism, derive its equations and render its C file (SymPy: the cold path)."""
    from ..codegen.auto_c import layout_of, render_c  # SymPy, imported only here
    from ..codegen.modal import modal_frequencies
    from ..eom import derive_eom

    mechanism = entry.build(**entry.kwargs)
    eom = derive_eom(mechanism)
    text = render_c(eom, entry.spec)
    digest = hashlib.sha256(text.encode()).hexdigest()[:16]
    # One directory per content: two processes deriving two versions of one model (a
    # user's file edited between calls) never write the same path, so neither compiles
    # the other's C under its own layout.
    src_dir = cache / "src" / digest
    src_dir.mkdir(parents=True, exist_ok=True)
    src = src_dir / f"{name}.c"
    if not src.is_file() or src.read_text() != text:
        write_text_atomic(src, text)
    return _Card(layout_of(eom), mechanism.parameter_table(), src, digest, mechanism.description,
                 modal_frequencies(eom))


def _read_card(path: Path) -> _Card | None:
    """A card from the model cache, or None when it is missing, unreadable or stale (its C
    file gone or changed)."""
    try:
        card = pickle.loads(path.read_bytes())
    except (OSError, pickle.UnpicklingError, EOFError, AttributeError, ImportError, TypeError, ValueError):
        return None
    if not isinstance(card, _Card) or not card.source.is_file():
        return None
    if hashlib.sha256(card.source.read_bytes()).hexdigest()[:16] != card.content_hash:
        return None
    return card


def prepare_model(name: str, install: AutoInstall | None = None, cache_dir: Path | None = None) -> Model:
    """Model `name` ready to run: derived and rendered once, then cached in-process and
    on disk (its card by the catalog recipe and the generator's sources, its executable
    by content), so that a warm call runs no SymPy.  Nothing is compiled and AUTO is not
    looked for until `Model.executable` is first used; a user's mechanism that cannot be
    built (its own checks) raises ValueError here."""
    cache = Path(cache_dir or cache_root())
    entry = catalog_entry(name)
    # The spec is in the key: a user's model carries its file's hash there, so that an
    # edit between two calls of one session derives anew.
    key = (name, install.root if install is not None else None, cache, repr(entry.spec))
    if key in _MODEL_CACHE and _MODEL_CACHE[key].source.is_file():
        return _MODEL_CACHE[key]
    recipe = hashlib.sha256(f"{entry.recipe}\0{entry.spec!r}\0{_generator_fingerprint()}".encode()).hexdigest()[:16]
    # File names from the spec's name: a user model's name is a path (``file.py:function``).
    card_path = cache / "cards" / f"{entry.spec.name}-{recipe}.pkl"
    card = _read_card(card_path)
    if card is None:
        card = _derive(entry, entry.spec.name, cache)
        card_path.parent.mkdir(parents=True, exist_ok=True)
        write_atomic(card_path, lambda tmp: tmp.write_bytes(pickle.dumps(card)))
    model = Model(name, entry, card.parameters, card.layout, card.source, card.content_hash, card.description,
                  modal=card.modal, exe_dir=cache / "exe", install=install)
    _MODEL_CACHE[key] = model
    return model


def clear_model_cache() -> None:
    """Forget the in-process models (the disk cache stays): the next call re-reads it."""
    _MODEL_CACHE.clear()
