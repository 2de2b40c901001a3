"""Blender tier: tests run inside the bpy module, with the extension enabled from this tree.

Without bpy the tier is skipped, unless MANIFOLD_BEZIER_REQUIRE_BPY is set (the test command sets
it), in which case a missing bpy is an error."""

import os
import sys

import pytest

try:
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "dev"))
    import sandbox
except ImportError as error:
    if os.environ.get("MANIFOLD_BEZIER_REQUIRE_BPY"):
        raise
    pytest.skip(f"bpy is not importable here ({error}); run dev/test.sh", allow_module_level=True)

import bpy  # noqa: E402


@pytest.fixture(scope="session")
def addon():
    module = sandbox.enable()
    yield module
    sandbox.disable()


@pytest.fixture
def scene(addon):
    sandbox.fresh_scene()
    return bpy.context.scene


@pytest.fixture
def undo():
    return sandbox.undo_context
