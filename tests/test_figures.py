"""The figures generator writes every figure, deterministically, from one command."""

import subprocess
import sys

import matplotlib

matplotlib.use("Agg")

import pytest
from PIL import Image

from basketbro_edu import figures

NAMES = ["shot_joints.png", "shot_flight.png", "workspace.png", "singularity_map.png", "make_map.png"]


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory):
    first, second = tmp_path_factory.mktemp("first"), tmp_path_factory.mktemp("second")
    return figures.generate(first), figures.generate(second)


def test_every_figure_is_written(two_runs):
    written, _ = two_runs
    assert [path.name for path in written] == NAMES
    for path in written:
        with Image.open(path) as image:
            assert image.format == "PNG" and image.width >= 600 and image.height >= 400
            assert "Software" not in image.info  # no version stamp: the bytes depend on the figure only


def test_two_runs_give_identical_bytes(two_runs):
    for a, b in zip(*two_runs):
        assert a.read_bytes() == b.read_bytes(), a.name


def test_the_command_line_writes_into_the_folder_it_is_given(tmp_path):
    done = subprocess.run([sys.executable, "-m", "basketbro_edu.figures", "--out", str(tmp_path / "out")],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == sorted(NAMES)
    assert "wrote" in done.stdout


def test_the_default_folder_is_figures_at_the_repository_root():
    assert figures.default_output_dir().name == "figures"
    assert (figures.default_output_dir().parent / "pyproject.toml").exists()
