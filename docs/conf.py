"""Sphinx configuration of the flexmech-auto documentation.

Build with ``make docs`` (HTML into ``docs/_build/html``, warnings as errors), or by hand::

    .venv/bin/python -m sphinx -W --keep-going -b html docs docs/_build/html

The API reference is autodoc over the package's numpydoc docstrings (sphinx.ext.napoleon,
part of Sphinx).  The figures of the tutorial are made at build time by the scripts in
``examples/`` (the local extension ``_ext/flexmech_docs.py`` runs each one into
``docs/_generated/``, again only when the script or the package changed), and the CLI
reference is printed from ``flexmech_auto.cli.build_parser()`` at build time.
"""

from __future__ import annotations

import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(DOCS / "_ext"))
try:
    import flexmech_auto
except ImportError:                      # not installed: the checkout's package
    sys.path.insert(0, str(ROOT))
    import flexmech_auto

project = "flexmech-auto"
author = "the flexmech-auto authors"
copyright = "the flexmech-auto authors; method and figures after Beale & Lee (1996)"
release = flexmech_auto.__version__
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "flexmech_docs",
]

exclude_patterns = ["_build", "_generated", "Thumbs.db", ".DS_Store"]
# `name` in a docstring is a cross-reference where Sphinx knows the name (numpydoc's
# convention, as scipy uses it); an unknown one is set as code, silently.
default_role = "py:obj"

# numpydoc-style sections (Parameters, Returns, Raises, Attributes ...); Attributes as
# :ivar: fields, so that a dataclass field autodoc also lists is not described twice.
napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_use_ivar = True
napoleon_use_rtype = False

autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_typehints_description_target = "documented_params"
autodoc_default_options = {"members": True, "show-inheritance": False}
autodoc_preserve_defaults = True
autoclass_content = "class"

html_theme = "alabaster"
html_title = f"flexmech-auto {release}"
html_static_path: list[str] = []
html_theme_options = {
    "description": "Where high-speed flexible mechanisms lose stability: AUTO-07p periodic-orbit "
                   "continuation after Beale & Lee (1996)",
    "fixed_sidebar": True,
    "page_width": "1100px",
}
html_sidebars = {"**": ["about.html", "navigation.html", "searchbox.html"]}
html_show_sourcelink = False

# flexmech_docs: the example scripts run at build time, and the figures they write.
flexmech_examples_dir = str(ROOT / "examples")
flexmech_generated_dir = str(DOCS / "_generated")
# Seconds one example may take before the build fails (the whole set takes about a minute).
flexmech_example_timeout = 900.0
# Runs of the examples to take instead of running them again, when made the same way
# (``DIR/NAME/result.json`` with the same stamp): the test suite's, which its docs build
# test passes with ``-D flexmech_prebuilt_dir=DIR`` (tests/conftest.py `example_output`).
flexmech_prebuilt_dir = ""
