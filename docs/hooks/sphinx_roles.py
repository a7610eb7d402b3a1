"""MkDocs hook: the docstrings' Sphinx roles (``:meth:`x```) read as plain code in the API reference.

mkdocstrings renders the role's target as code and leaves the role's name before it; the name is
dropped here (the target stays, as code).
"""
import re

_ROLE = re.compile(r":(?:py:)?(?:mod|meth|func|attr|class|data|obj|exc):(?=<code)")


def on_page_content(html, page, config, files):
    return _ROLE.sub("", html)
