"""Sphinx extension of the flexmech-auto docs: the example scripts run at build time, and
the ``flexmech`` command's help printed from its parser.

* On ``builder-inited`` every ``examples/*.py`` runs as a user runs it,
  ``python examples/NAME.py NAME`` in a scratch directory, and its output directory
  (figures, tables, AUTO's raw files) and its printed output (``output.txt``) go to
  ``docs/_generated/NAME/``.  A script runs again only when its text or the package's
  sources changed (a content hash in ``docs/_generated/NAME/.stamp``).  A script that
  fails, or that writes no ``wrote PATH`` line, fails the build with its output.
  ``-D flexmech_prebuilt_dir=DIR`` (the test suite's, tests/conftest.py `example_output`)
  takes a script's run from ``DIR/NAME/`` instead of running it again, when that run was
  made the same way (``result.json``: exit 0, the same stamp; its output directory in
  ``work/NAME/``).
* ``.. flexmech-constants:: MODULE`` with one name a line: a table of those module-level
  constants with their values and the comments above them in the source, read at build
  time (a name that is gone fails the build); ``NAME -- text`` gives the text for a
  constant the source leaves uncommented.
* ``.. flexmech-exports::``: a table of `flexmech_auto.__all__`, each name linked to where
  the reference documents it.
* Two numpydoc forms that sphinx.ext.napoleon renders wrongly are rewritten before it
  sees them (`numpydoc_for_napoleon`): an Attributes entry naming several attributes
  (``V, amplitude : ndarray``) becomes one entry each, and a property's docstring is
  not taken for ``type: description`` at its first colon (a property's type is its
  annotation).
* ``.. flexmech-help::`` prints ``flexmech --help``; ``.. flexmech-help:: curve`` prints
  ``flexmech curve --help``.  The text comes from `flexmech_auto.cli.build_parser` at
  build time, so it never goes stale; a subcommand that no directive prints is a warning
  (an error under ``-W``).

Nothing here is part of the package.
"""

from __future__ import annotations

import argparse
import ast
import re
import hashlib
import importlib
import inspect
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

from docutils import nodes
from docutils.parsers.rst import directives
from sphinx.application import Sphinx
from sphinx.errors import ExtensionError
from sphinx.util import logging
from sphinx.util.docutils import SphinxDirective

logger = logging.getLogger(__name__)

# Terminal width the help text is formatted for (argparse reads $COLUMNS).
HELP_COLUMNS = 92
# The package sources whose change runs the examples again (with the examples' own text).
_SOURCE_PATTERNS = ("flexmech_auto/**/*.py", "flexmech_auto/codegen/templates/*.in", "csrc/*.c", "csrc/*.h")


# ----------------------------------------------------------------------------- examples

def _sources_hash(root: Path) -> str:
    h = hashlib.sha256()
    for pattern in _SOURCE_PATTERNS:
        for f in sorted(root.glob(pattern)):
            if "__pycache__" in f.parts:
                continue
            h.update(f.relative_to(root).as_posix().encode() + b"\0" + f.read_bytes())
    return h.hexdigest()


def _stamp(script: Path, sources: str) -> str:
    return hashlib.sha256(script.read_bytes() + b"\0" + sources.encode() + b"\0" + sys.executable.encode()).hexdigest()


def _run_example(script: Path, generated: Path, timeout: float) -> float:
    """Run one example into ``generated/NAME`` (through a scratch directory, replaced
    whole on success).  Returns its wall time."""
    name = script.stem
    scratch = generated / f".work-{name}-{os.getpid()}"
    shutil.rmtree(scratch, ignore_errors=True)
    scratch.mkdir(parents=True)
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONUNBUFFERED="1")
    start = time.perf_counter()
    try:
        proc = subprocess.run([sys.executable, str(script), name], cwd=scratch, env=env, capture_output=True,
                              text=True, timeout=timeout)
    except subprocess.TimeoutExpired as err:
        shutil.rmtree(scratch, ignore_errors=True)
        raise ExtensionError(f"examples/{script.name} took more than {timeout:g} s") from err
    seconds = time.perf_counter() - start
    if proc.returncode != 0:
        shutil.rmtree(scratch, ignore_errors=True)
        raise ExtensionError(f"examples/{script.name} exited with {proc.returncode}:\n{proc.stdout}\n{proc.stderr}")
    wrote = [line.split(None, 1)[1] for line in proc.stdout.splitlines() if line.startswith("wrote ")]
    missing = [p for p in wrote if not (scratch / p).is_file()]
    if not wrote or missing:
        shutil.rmtree(scratch, ignore_errors=True)
        raise ExtensionError(f"examples/{script.name} " + (f"did not write {missing}" if missing else
                             "printed no 'wrote PATH' line") + f":\n{proc.stdout}")
    out = scratch / name
    out.mkdir(exist_ok=True)
    _install(out, proc.stdout, generated, name)
    shutil.rmtree(scratch, ignore_errors=True)
    return seconds


def _install(out: Path, stdout: str, generated: Path, name: str) -> None:
    """`out` (a script's output directory) with its printed output as ``output.txt``
    becomes ``generated/NAME``, replacing the old one whole."""
    (out / "output.txt").write_text(stdout)
    final = generated / name
    old = generated / f".old-{name}-{os.getpid()}"
    if final.exists():
        final.rename(old)
    out.rename(final)
    shutil.rmtree(old, ignore_errors=True)


def _take_prebuilt(script: Path, prebuilt: Path, generated: Path, stamp: str) -> bool:
    """The run of `script` in ``prebuilt/NAME`` (result.json and work/NAME/, as
    tests/conftest.py writes them) into ``generated/NAME``, when it ran the same script on
    the same sources and exited 0 having written every file it names; False otherwise."""
    name = script.stem
    try:
        result = json.loads((prebuilt / name / "result.json").read_text())
    except (OSError, ValueError):
        return False
    out = Path(result.get("work", prebuilt / name / "work")) / name
    wrote = [line.split(None, 1)[1] for line in result.get("stdout", "").splitlines() if line.startswith("wrote ")]
    if (result.get("returncode") != 0 or result.get("stamp") != stamp or not wrote or not out.is_dir()
            or not all((out.parent / p).is_file() for p in wrote)):
        return False
    copy = generated / f".prebuilt-{name}-{os.getpid()}"
    shutil.rmtree(copy, ignore_errors=True)
    shutil.copytree(out, copy)
    _install(copy, result["stdout"], generated, name)
    return True


def run_examples(app: Sphinx) -> None:
    examples = Path(app.config.flexmech_examples_dir)
    generated = Path(app.config.flexmech_generated_dir)
    prebuilt = Path(app.config.flexmech_prebuilt_dir) if app.config.flexmech_prebuilt_dir else None
    generated.mkdir(parents=True, exist_ok=True)
    sources = _sources_hash(examples.parent)
    for script in sorted(examples.glob("*.py")):
        stamp = _stamp(script, sources)
        stamp_file = generated / script.stem / ".stamp"
        if stamp_file.is_file() and stamp_file.read_text() == stamp:
            logger.info(f"flexmech_docs: examples/{script.name}: up to date")
            continue
        if prebuilt is not None and _take_prebuilt(script, prebuilt, generated, stamp):
            stamp_file.write_text(stamp)
            logger.info(f"flexmech_docs: examples/{script.name}: the run in {prebuilt / script.stem} taken")
            continue
        logger.info(f"flexmech_docs: running examples/{script.name} ...")
        seconds = _run_example(script, generated, app.config.flexmech_example_timeout)
        (generated / script.stem / ".stamp").write_text(stamp)
        logger.info(f"flexmech_docs: examples/{script.name}: {seconds:.1f} s")


# ----------------------------------------------------------------------------- docstrings

_SECTION_RULE = re.compile(r"^\s*-{3,}\s*$")
_SEVERAL_NAMES = re.compile(r"^(?P<names>\w+(?:\s*,\s*\w+)+)\s*:\s*(?P<type>.*)$")


def _split_attribute_entries(lines: list[str]) -> list[str]:
    """In an ``Attributes`` section, ``a, b : type`` + description -> one entry each."""
    out, k, in_attributes = [], 0, False
    while k < len(lines):
        line = lines[k]
        if k + 1 < len(lines) and _SECTION_RULE.match(lines[k + 1]) and line.strip():
            in_attributes = line.strip() == "Attributes"
            out += [line, lines[k + 1]]
            k += 2
            continue
        match = _SEVERAL_NAMES.match(line) if in_attributes else None
        if match is None:
            out.append(line)
            k += 1
            continue
        j = k + 1
        while j < len(lines) and (lines[j].startswith((" ", "\t")) or
                                  (not lines[j].strip() and j + 1 < len(lines) and lines[j + 1].startswith(" "))):
            j += 1
        for name in re.split(r"\s*,\s*", match["names"]):
            out.append(f"{name} : {match['type']}" if match["type"] else name)
            out += lines[k + 1:j]
        k = j
    return out


_PLAIN_PROPERTIES: dict[str, list[str]] = {}


def numpydoc_for_napoleon(app, what, name, obj, options, lines: list[str]) -> None:
    """Runs before napoleon (priority 400 < its 500); edits `lines` in place."""
    if what in ("property", "attribute") and not any(_SECTION_RULE.match(x) for x in lines):
        # napoleon reads "Text before: text after" as "type: description"; a plain
        # property docstring is kept as written (`restore_plain_properties`)
        _PLAIN_PROPERTIES[name] = list(lines)
    lines[:] = _split_attribute_entries(lines)


def restore_plain_properties(app, what, name, obj, options, lines: list[str]) -> None:
    """Runs after napoleon (priority 600): a property's plain docstring as written."""
    if name in _PLAIN_PROPERTIES:
        lines[:] = _PLAIN_PROPERTIES.pop(name)


# ----------------------------------------------------------------------------- constants

def _comments(module) -> dict[str, str]:
    """name -> the comment block right above its assignment (and any comment on its
    line), for the module-level assignments of `module`'s source.  An assignment with
    no comment of its own directly below another shares that one's block when the block
    names it (``# ... at most FILL_CURVES in each of FILL_ROUNDS rounds``)."""
    source = inspect.getsource(module)
    lines = source.splitlines()
    found: dict[str, str] = {}
    previous, shared = None, ""
    for node in ast.parse(source).body:
        targets = node.targets if isinstance(node, ast.Assign) else [node.target] if isinstance(
            node, ast.AnnAssign) else []
        above, k = [], node.lineno - 2
        while k >= 0 and lines[k].lstrip().startswith("#"):
            above.insert(0, lines[k].strip().lstrip("#").strip())
            k -= 1
        names = [t.id for t in targets if isinstance(t, ast.Name)]
        if not above and previous is not None and previous.end_lineno == node.lineno - 1 \
                and any(re.search(rf"\b{n}\b", shared) for n in names):
            block = shared
        else:
            block = " ".join(above)
        first = lines[node.lineno - 1]
        inline = first.split("#", 1)[1].strip() if "#" in first and node.end_lineno == node.lineno else ""
        for target in targets:
            if isinstance(target, ast.Name):
                found[target.id] = " ".join(x for x in (block, inline) if x)
        previous, shared = (node, block) if targets else (None, "")
    return found


def _value_text(value) -> str:
    if isinstance(value, dict):
        return ", ".join(f"{k} = {v!r}" for k, v in value.items())
    return repr(value)


def _table(header: tuple[str, ...], rows: list[list[nodes.Node]], widths: tuple[int, ...]) -> nodes.table:
    table = nodes.table(classes=["flexmech-table"])
    group = nodes.tgroup(cols=len(header))
    table += group
    for w in widths:
        group += nodes.colspec(colwidth=w)
    head = nodes.thead()
    group += head
    row = nodes.row()
    for title in header:
        row += nodes.entry("", nodes.paragraph(text=title))
    head += row
    body = nodes.tbody()
    group += body
    for cells in rows:
        row = nodes.row()
        for cell in cells:
            row += nodes.entry("", cell)
        body += row
    return table


class FlexmechConstants(SphinxDirective):
    """``.. flexmech-constants:: flexmech_auto.continuation.relocate`` with a name a line: name,
    value and source comment of each, as the package has them now."""

    required_arguments = 1
    has_content = True

    def run(self):
        try:
            module = importlib.import_module(self.arguments[0])
        except ImportError as err:
            raise self.error(f"cannot import {self.arguments[0]}: {err}") from None
        comments = _comments(module)
        rows = []
        for line in (x.strip() for x in self.content if x.strip()):
            # "NAME" or "NAME -- what it is", the text for a constant the source leaves uncommented
            name, _, note = (part.strip() for part in line.partition(" -- "))
            if not hasattr(module, name):
                raise self.error(f"{self.arguments[0]} has no constant {name!r} (any more?)")
            rows.append([nodes.paragraph("", "", nodes.literal(text=name)),
                         nodes.paragraph("", "", nodes.literal(text=_value_text(getattr(module, name)))),
                         nodes.paragraph(text=comments.get(name) or note)])
        self.env.note_dependency(inspect.getsourcefile(module))
        return [_table(("constant", "value", "what the source says"), rows, (18, 22, 60))]


class FlexmechExports(SphinxDirective):
    """``.. flexmech-exports::``: every name of `flexmech_auto.__all__`, linked to its
    documented home, with the first line of its docstring."""

    has_content = False

    def run(self):
        import flexmech_auto

        rows = []
        for name in flexmech_auto.__all__:
            obj = getattr(flexmech_auto, name)
            if not callable(obj):
                continue
            home = _documented_home(obj, name)
            text = f"`~{home}`"
            para = nodes.paragraph()
            self.state.nested_parse(self._lines(text), self.content_offset, para)
            summary = (inspect.getdoc(obj) or "").split("\n\n")[0].replace("\n", " ").replace("``", "").replace("`", "")
            rows.append([para, nodes.paragraph(text=summary)])
        return [_table(("name", "what it is"), rows, (25, 75))]

    @staticmethod
    def _lines(text: str):
        from docutils.statemachine import StringList

        return StringList([text], source="flexmech-exports")


def _documented_home(obj, name: str) -> str:
    """Where the reference documents `obj`: the shortest package path below flexmech_auto
    whose ``__all__`` lists it (``flexmech_auto.fortfiles.read_fort7``), else its module."""
    parts = obj.__module__.split(".")
    for k in range(2, len(parts) + 1):
        module = importlib.import_module(".".join(parts[:k]))
        if name in getattr(module, "__all__", ()):
            return f"{'.'.join(parts[:k])}.{name}"
    return f"{obj.__module__}.{obj.__qualname__}"


# ----------------------------------------------------------------------------- CLI help

def _parser():
    from flexmech_auto.cli import build_parser

    return build_parser()


def _subcommands(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:                  # argparse offers no public way to the subparsers
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def help_text(command: str | None = None) -> str:
    """``flexmech --help`` or ``flexmech COMMAND --help``, formatted for HELP_COLUMNS."""
    saved = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = str(HELP_COLUMNS)
    try:
        parser = _parser()
        if command is None:
            return parser.format_help()
        commands = _subcommands(parser)
        if command not in commands:
            raise KeyError(command, sorted(commands))
        return commands[command].format_help()
    finally:
        if saved is None:
            os.environ.pop("COLUMNS", None)
        else:
            os.environ["COLUMNS"] = saved


class FlexmechHelp(SphinxDirective):
    """``.. flexmech-help:: [COMMAND]``: the help of ``flexmech [COMMAND]`` as a literal block."""

    optional_arguments = 1
    has_content = False
    option_spec = {"caption": directives.unchanged}

    def run(self):
        command = self.arguments[0] if self.arguments else None
        try:
            text = help_text(command)
        except KeyError as err:
            raise self.error(f"flexmech has no subcommand {command!r}; it has {', '.join(err.args[1])}") from None
        if not hasattr(self.env, "flexmech_help_seen"):
            self.env.flexmech_help_seen = {}
        self.env.flexmech_help_seen.setdefault(self.env.docname, set()).add(command or "")
        block = nodes.literal_block(text, text)
        block["language"] = "text"
        return [block]


def check_every_command_shown(app: Sphinx, env) -> None:
    seen = set().union(*getattr(env, "flexmech_help_seen", {}).values())
    for name in sorted(_subcommands(_parser())):
        if name not in seen:
            logger.warning(f"flexmech_docs: `flexmech {name}` has no `.. flexmech-help:: {name}` in the docs",
                           type="flexmech_docs")


def merge_seen(app, env, docnames, other) -> None:
    if not hasattr(env, "flexmech_help_seen"):
        env.flexmech_help_seen = {}
    for docname in docnames:
        if docname in getattr(other, "flexmech_help_seen", {}):
            env.flexmech_help_seen[docname] = other.flexmech_help_seen[docname]


def purge_seen(app, env, docname) -> None:
    """A document read again records its directives again (one removed must not linger)."""
    getattr(env, "flexmech_help_seen", {}).pop(docname, None)


def setup(app: Sphinx):
    app.add_config_value("flexmech_examples_dir", "", "env")
    app.add_config_value("flexmech_generated_dir", "", "env")
    app.add_config_value("flexmech_example_timeout", 900.0, "env")
    app.add_config_value("flexmech_prebuilt_dir", "", "env")
    app.connect("builder-inited", run_examples)
    app.connect("autodoc-process-docstring", numpydoc_for_napoleon, priority=400)
    app.connect("autodoc-process-docstring", restore_plain_properties, priority=600)
    app.add_directive("flexmech-help", FlexmechHelp)
    app.add_directive("flexmech-constants", FlexmechConstants)
    app.add_directive("flexmech-exports", FlexmechExports)
    app.connect("env-check-consistency", check_every_command_shown)
    app.connect("env-merge-info", merge_seen)
    app.connect("env-purge-doc", purge_seen)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True, "env_version": 1}
