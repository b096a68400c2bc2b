"""Sphinx configuration of the book: the README, docs/, the executed notebooks as they are
committed, and an API reference generated from the docstrings (`make book`).

The source folder is the repository's root (so that every relative link of the README and
docs/ resolves as it does on disk) and this folder is the configuration folder
(`sphinx-build -c book . OUT`); `include_patterns` picks the pages. The notebooks are not
executed: their pages show the outputs that papermill wrote and nbval checks.

Sphinx with MyST-NB is used directly: Jupyter Book 2 builds with the MyST command line
tools, which need Node.js, and Jupyter Book 1 is a layer over this same Sphinx stack.
"""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

BOOK = Path(__file__).resolve().parent
ROOT = BOOK.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(BOOK / "_ext"))

project = "balking"
author = "the balking authors"
copyright = "the balking authors"
root_doc = "book/index"

extensions = [
    "myst_nb",
    "numpydoc",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "landing",
    "plain_bars",
    "mathml",
]

include_patterns = [
    "book/**",
    "README.md",
    "CONTRIBUTING.md",
    "benchmarks/*.md",
    "docs/*.md",
    "notebooks/[0-9][0-9]_*.ipynb",
]
exclude_patterns = [
    ".venv", ".git", ".cache", ".hypothesis", "_build", "build", "data", "balking",
    "tests", "tools", "examples", "book/_templates",
    "notebooks/.stamps", "notebooks/.ipynb_checkpoints",
]
templates_path = [str(BOOK / "_templates")]

# Warnings are errors (make book runs sphinx-build -W): a reference that does not resolve
# is a warning too.
nitpicky = True

# MyST: GitHub's heading anchors (the README and docs/ link to them), and the notebooks'
# `$...$` formulas, written as MathML (book/_ext/mathml.py) rather than by MathJax.
myst_heading_anchors = 6
myst_enable_extensions = ["dollarmath"]
html_math_renderer = "mathml"

# MyST-NB: the committed outputs, never a run.
nb_execution_mode = "off"
nb_merge_streams = True
# The markdown the notebooks print (their tables) is read as MyST, as their own cells.
nb_render_markdown_format = "myst"

# The API reference: one page per module, generated from the docstrings at build time.
autosummary_generate = True
autodoc_typehints = "none"
autodoc_member_order = "bysource"
# A module's public names are its `__all__` and what it defines without a leading underscore
# (as tests/test_api_docs.py reads them): autodoc documents what a module defines.
autodoc_default_options = {"members": True, "ignore-module-all": True}
numpydoc_show_class_members = False
numpydoc_xref_param_type = False
# numpydoc reports a section it does not know (and leaves its text out) as a Python warning,
# which sphinx-build -W does not see: it is an error here.
warnings.filterwarnings("error", category=UserWarning, module="numpydoc")

# sphinx-book-theme: Jupyter Book's layout for pages of executed notebooks (their cells and
# outputs styled, a table of contents beside each page), on pydata-sphinx-theme, whose
# fonts and scripts come with the package (nothing from another address). No download
# button: the pages' sources are not copied into the site.
html_theme = "sphinx_book_theme"
html_title = "balking: cooperative queuing policies, reproduced"
# The reader's system colour scheme until they pick one (an empty mode is an error in the console).
html_context = {"default_mode": "auto"}
html_theme_options = {
    "use_download_button": False,
    "use_fullscreen_button": False,
    "show_toc_level": 2,
    "navigation_with_keys": False,
}
html_extra_path = ["_extra"]
html_copy_source = False
html_show_sourcelink = False
