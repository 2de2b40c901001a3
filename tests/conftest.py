"""The repository's root is the extension's package, not a package of tests: pytest would import
its __init__.py (which needs Blender) as a package above every test, and cannot at all where the
checkout's directory name is no Python identifier (a clone into `manifold-bezier`). Its set-up is
skipped."""

import pytest


def pytest_collection_modifyitems(session, items):
    root = session.config.rootpath
    for item in items:
        for node in item.listchain():
            if isinstance(node, pytest.Package) and node.path == root:
                node.setup = lambda: None
