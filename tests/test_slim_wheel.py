"""experiments/slim_wheel.py drops folders from a wheel (and their RECORD lines), and the wheel
still installs; a prefix that matches nothing is refused by name."""

import importlib.util
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SCRIPT = REPO / "experiments" / "slim_wheel.py"
_spec = importlib.util.spec_from_file_location("slim_wheel", SCRIPT)
slim_wheel = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(slim_wheel)

FILES = {"toy/__init__.py": "VALUE = 7\n",
         "toy/test_data/model.xml": "<mujoco/>\n" * 500,
         "toy/test_data/deep/mesh.stl": "solid\n" * 100,
         "toy/test_datum.py": "KEPT = True\n"}  # shares a prefix's letters, not its folder


def _wheel(folder: Path) -> Path:
    """A valid pure-Python wheel of the package `toy` holding FILES."""
    info = "toy-0.1.dist-info"
    meta = {f"{info}/METADATA": "Metadata-Version: 2.1\nName: toy\nVersion: 0.1\n",
            f"{info}/WHEEL": "Wheel-Version: 1.0\nGenerator: test\nRoot-Is-Purelib: true\n"
                             "Tag: py3-none-any\n"}
    members = {**FILES, **meta}
    record = "".join(f"{name},,\n" for name in members) + f"{info}/RECORD,,\n"
    path = folder / "toy-0.1-py3-none-any.whl"
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as wheel:
        for name, text in members.items():
            wheel.writestr(name, text)
        wheel.writestr(f"{info}/RECORD", record)
    return path


def test_slim_drops_the_folder_and_its_record_lines_and_still_installs(tmp_path):
    wheel = _wheel(tmp_path)
    dropped = slim_wheel.slim(wheel, ["toy/test_data/"])
    assert dropped == {"toy/test_data/": len(FILES["toy/test_data/model.xml"])
                       + len(FILES["toy/test_data/deep/mesh.stl"])}
    with zipfile.ZipFile(wheel) as slim:
        names = set(slim.namelist())
        record = slim.read("toy-0.1.dist-info/RECORD").decode()
        assert slim.read("toy/__init__.py").decode() == FILES["toy/__init__.py"]
    assert not any(name.startswith("toy/test_data/") for name in names)
    assert {"toy/__init__.py", "toy/test_datum.py"} <= names
    assert "test_data/" not in record and "toy/test_datum.py,," in record
    target = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-index", "--no-deps",
                    "--disable-pip-version-check", "--target", str(target), str(wheel)],
                   check=True, capture_output=True)
    assert (target / "toy" / "__init__.py").read_text() == "VALUE = 7\n"
    assert not (target / "toy" / "test_data").exists()


@pytest.mark.parametrize("prefix, message", [
    ("toy/models/", "has nothing under toy/models/"),
    ("toy/test_data", "must be a folder inside the wheel"),
    ("/toy/test_data/", "must be a folder inside the wheel"),
])
def test_slim_refuses_a_prefix_that_is_no_folder_of_the_wheel(tmp_path, prefix, message):
    wheel = _wheel(tmp_path)
    before = wheel.read_bytes()
    with pytest.raises(ValueError, match=message):
        slim_wheel.slim(wheel, [prefix])
    assert wheel.read_bytes() == before
    proc = subprocess.run([sys.executable, str(SCRIPT), str(wheel), prefix],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and message in proc.stderr
