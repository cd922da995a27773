"""Sphinx configuration of the aeroflex API reference (built by ``tests/test_docs.py``, slow)."""

import aeroflex

project = "aeroflex"
release = version = aeroflex.__version__
extensions = ["sphinx.ext.autodoc", "sphinx.ext.autosummary", "numpydoc"]
autosummary_generate = True
autodoc_default_options = {"members": True, "show-inheritance": False}
autodoc_member_order = "bysource"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
default_role = "py:obj"
html_theme = "alabaster"
exclude_patterns = ["_build"]
