"""The package list in pyproject.toml covers every package folder, and a real (non-editable) install works."""

from __future__ import annotations

import subprocess
import sys
import tomllib

from conftest import REPO


def _declared():
    config = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]
    return set(config["packages"]), config["package-dir"]


def test_every_package_folder_is_listed():
    packages, package_dir = _declared()
    on_disk = {"mute_slam." + ".".join(p.parent.relative_to(REPO / "src" / "mute_slam").parts)
               for p in (REPO / "src" / "mute_slam").rglob("__init__.py")}
    on_disk = {name.rstrip(".") for name in on_disk}
    on_disk |= {"mute_slam.callbacks." + ".".join(p.parent.relative_to(REPO / "callbacks").parts)
                for p in (REPO / "callbacks").rglob("__init__.py")}
    on_disk = {name.rstrip(".") for name in on_disk}
    assert on_disk == packages, f"missing from pyproject: {on_disk - packages}, stale: {packages - on_disk}"
    assert package_dir["mute_slam.callbacks"] == "callbacks"


def test_non_editable_install_has_callbacks_and_kernel_source(tmp_path):
    target = tmp_path / "site"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-build-isolation",
         "--target", str(target), str(REPO)],
        check=True, capture_output=True,
    )
    site = next(p for p in sys.path if p.endswith("site-packages"))
    # -S: no .pth files, so the editable finder of the development install cannot serve the import.
    code = (
        f"import sys; sys.path[:0] = [{str(target)!r}, {site!r}]; import mute_slam.callbacks as c; "
        "import mute_slam.encoding.cpp_kernel as k; print(c.__file__); print(k._SOURCE.is_file())"
    )
    out = subprocess.run([sys.executable, "-S", "-c", code], check=True, capture_output=True, text=True,
                         cwd=tmp_path).stdout.split()
    assert out[0].startswith(str(target)) and out[1] == "True"


def test_console_script_help():
    out = subprocess.run([sys.executable, "-m", "mute_slam.cli", "--help"], check=True, capture_output=True, text=True)
    assert "fit" in out.stdout
