"""Install tier: build the zip with Blender's own extension tool, validate it, install it into a
throwaway user directory, enable, run the operator and the command line, disable."""

import glob
import importlib.util
import json
import os
import re
import shutil
import subprocess
import sys
import zipfile

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
HERE = os.path.dirname(os.path.abspath(__file__))


def extension_tool():
    spec = importlib.util.find_spec("bpy")
    if spec is None:
        if os.environ.get("MANIFOLD_BEZIER_REQUIRE_BPY"):
            raise RuntimeError("bpy is not installed in this Python")
        pytest.skip("bpy is not installed here; run dev/test.sh")
    (tool,) = glob.glob(os.path.join(spec.submodule_search_locations[0], "*", "scripts", "addons_core",
                                     "bl_pkg", "cli", "blender_ext.py"))
    return tool


def run_tool(*args):
    return subprocess.run([sys.executable, extension_tool(), *args], capture_output=True, text=True,
                          timeout=300)


@pytest.fixture(scope="module")
def built_zip(tmp_path_factory):
    out = tmp_path_factory.mktemp("build")
    result = run_tool("build", "--source-dir", REPO, "--output-dir", str(out))
    assert result.returncode == 0, result.stdout + result.stderr
    (path,) = glob.glob(str(out / "*.zip"))
    return path


@pytest.mark.install
def test_manifest_validates():
    result = run_tool("validate", REPO)
    assert result.returncode == 0 and "Success" in result.stdout, result.stdout + result.stderr


@pytest.mark.install
def test_zip_ships_the_extension_and_nothing_else(built_zip):
    names = zipfile.ZipFile(built_zip).namelist()
    assert os.path.basename(built_zip) == "manifold_bezier-0.1.0.zip"
    for required in ("blender_manifest.toml", "__init__.py", "manifolds/__init__.py",
                     "manifolds/decasteljau.py", "operators/sphere_curves.py", "ui/panels.py"):
        assert required in names
    assert "cli.py" in names and "figures/__init__.py" in names
    for excluded in ("tests/", "bench/", "dev/", ".ci/", ".git/", "__pycache__/", "docs/", "out/", "flamenco/"):
        assert not any(name.startswith(excluded) or f"/{excluded}" in name for name in names), excluded
    assert "conftest.py" not in names and "pytest.ini" not in names


@pytest.mark.install
def test_install_enable_run_disable_in_a_throwaway_user_directory(built_zip, tmp_path):
    user_dir = tmp_path / "blender-user"
    user_dir.mkdir()
    result = subprocess.run([sys.executable, os.path.join(HERE, "install_check.py"), built_zip, str(user_dir)],
                            capture_output=True, text=True, timeout=300, cwd=str(tmp_path))
    assert result.returncode == 0, result.stdout + result.stderr
    (line,) = [line for line in result.stdout.splitlines() if line.startswith("RESULT ")]
    seen = json.loads(line[len("RESULT "):])
    assert seen["enabled"] and seen["operator"] == ["FINISHED"]
    assert seen["installed_at"].startswith(os.path.realpath(str(user_dir)))
    assert seen["points"] == 20 and seen["norms"] == [1.0, 1.0, 1.0]
    assert seen["cli_registered"] and seen["cli_status"] == 0 and seen["cli_png_bytes"] > 0
    assert seen["disabled"] and seen["operator_gone"] and seen["property_gone"] and seen["cli_unregistered"]
    assert "Traceback" not in result.stderr and "Error" not in result.stdout.replace("RESULT", ""), result.stderr


def readme_build_commands():
    """The commands of the README's build block ("In Blender"), comments dropped."""
    text = open(os.path.join(REPO, "README.md"), encoding="utf-8").read()
    block = text.split("## In Blender", 1)[1].split("```sh", 1)[1].split("```", 1)[0]
    return [line.split("#", 1)[0].strip() for line in block.splitlines() if line.split("#", 1)[0].strip()]


@pytest.mark.install
def test_the_readme_build_commands_work_in_a_fresh_copy(tmp_path):
    """The README's build commands, run as written (with this Python and its bpy's tool for the
    placeholders) in a copy of the source tree that has no dist/, make the zip the README names."""
    tool = extension_tool()
    copy = tmp_path / "source"
    shutil.copytree(REPO, copy, ignore=shutil.ignore_patterns(".git", ".venvs", "dist", "out", "__pycache__"))
    commands = readme_build_commands()
    assert commands and not (copy / "dist").exists()
    for command in commands:
        command = command.replace("<site-packages>/bpy/<version>/scripts/addons_core/bl_pkg/cli/blender_ext.py",
                                  tool)
        command = re.sub(r"^python\b", sys.executable, command)
        result = subprocess.run(command, shell=True, cwd=copy, capture_output=True, text=True, timeout=300)
        assert result.returncode == 0, (command, result.stdout + result.stderr)
    assert (copy / "dist" / "manifold_bezier-0.1.0.zip").is_file()
