"""Sphinx configuration of the powderbreak documentation.

Build (warnings are errors; no network is needed)::

    python -m sphinx -W --keep-going -b html docs docs/_build/html

``tests/test_docs.py`` runs this build in the test suite.
"""

import os
import sys

# Document the source tree next to this file, not an installed copy of the package.
sys.path.insert(0, os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "src")))

project = "powderbreak"
author = "powderbreak developers"
copyright = "powderbreak developers"  # noqa: A001 (Sphinx's name)
from powderbreak import __version__ as release  # noqa: E402

version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "numpydoc",
    "myst_parser",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store"]
language = "en"

# autodoc: members in source order, type hints stay in the signatures.
autodoc_default_options = {"members": True, "member-order": "bysource"}
autodoc_typehints = "signature"
autoclass_content = "class"

# numpydoc: no autosummary tables of class members (autodoc lists them), no xrefs of the
# free-text types ("float or array_like").
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

# MyST: the README's and model.md's Markdown as written; headings get anchors down to ###.
myst_heading_anchors = 3
myst_enable_extensions = []

html_theme = "alabaster"
html_theme_options = {"page_width": "1180px"}   # the model's formula blocks are wide
html_title = f"powderbreak {release}"
html_static_path = []
html_show_sourcelink = False


def _numpydoc_warnings_to_sphinx():
    """numpydoc reports a docstring it cannot parse (an unknown section, say) as a Python
    UserWarning, which ``sphinx -W`` does not see; send those to Sphinx's log, so that they
    fail the build like any other warning."""
    import warnings

    from sphinx.util import logging

    logger = logging.getLogger("numpydoc")
    show = warnings.showwarning

    def showwarning(message, category, filename, lineno, file=None, line=None):
        if "numpydoc" in filename:
            logger.warning(f"numpydoc: {message}")
        else:
            show(message, category, filename, lineno, file, line)

    warnings.filterwarnings("always", category=UserWarning, module="numpydoc")
    warnings.showwarning = showwarning


def _numpydoc_template_once():
    """numpydoc 1.x builds a jinja environment and compiles its docstring template anew for
    every documented object (about 1900 here: a quarter of the build). The same call, with
    the template compiled once per builder; only on numpydoc 1.x, whose function this
    replaces (another version is left to itself)."""
    import numpydoc
    import numpydoc.numpydoc as nd
    from numpydoc import docscrape, docscrape_sphinx as ds
    if not numpydoc.__version__.startswith("1.") or nd.get_doc_object is not ds.get_doc_object:
        return
    original = ds.get_doc_object
    templates = {}

    def get_doc_object(obj, what=None, doc=None, config=None, builder=None, **options):
        if options:                  # a call this does not know: numpydoc's own
            return original(obj, what=what, doc=doc, config=config, builder=builder, **options)
        config = {} if config is None else config
        if id(builder) not in templates:
            # numpydoc's own loader and environment, from one call that it makes itself
            probe = {}
            original(None, what="object", doc="", config=probe, builder=builder)
            templates[id(builder)] = probe["template"]
        config["template"] = templates[id(builder)]
        return docscrape.get_doc_object(obj, what=what, doc=doc, config=config,
                                        class_doc=ds.SphinxClassDoc,
                                        func_doc=ds.SphinxFunctionDoc,
                                        obj_doc=ds.SphinxObjDoc)

    nd.get_doc_object = get_doc_object


def setup(app):
    _numpydoc_warnings_to_sphinx()
    _numpydoc_template_once()
    # The README's size-distribution example is a ```csv block; Pygments has no CSV lexer,
    # so it is shown as plain text instead of warning.
    from pygments.lexers.special import TextLexer
    app.add_lexer("csv", TextLexer)
