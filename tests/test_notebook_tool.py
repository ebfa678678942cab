"""The notebook tooling (tools/execute_notebooks.py) and what it leaves in the stored notebooks."""

import base64
import copy
import json
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO / "tools"))
import execute_notebooks  # noqa: E402

NOTEBOOKS = sorted((REPO / "notebooks").glob("[0-9][0-9]_*.ipynb"))


def _load(path):
    return json.loads(path.read_text(encoding="utf-8"))


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_every_embedded_figure_is_the_one_in_figures(path):
    for cell in _load(path)["cells"]:
        for name, data in cell.get("attachments", {}).items():
            assert f"attachment:{name}" in "".join(cell["source"])
            assert base64.b64decode(data["image/png"]) == (REPO / "figures" / name).read_bytes(), (
                f"{path.name}: the embedded {name} is not figures/{name}: run tools/execute_notebooks.py")


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_a_saved_notebook_stays_under_a_megabyte(path):
    assert path.stat().st_size < 1_000_000


def test_embedding_turns_figure_links_into_attachments_and_is_idempotent():
    nb = {"cells": [{"cell_type": "markdown", "metadata": {}, "source": [
        "Text ![the joints](../figures/shot_joints.png) and ![a map](../figures/make_map.png)\n", "![gone](../figures/nope.png)"]},
        {"cell_type": "code", "metadata": {}, "source": ["x = '../figures/shot_joints.png'"], "outputs": []}]}
    assert execute_notebooks.embed_figures(nb) == 2
    source = "".join(nb["cells"][0]["source"])
    assert "![the joints](attachment:shot_joints.png)" in source and "![a map](attachment:make_map.png)" in source
    assert "![gone](../figures/nope.png)" in source  # no such figure: the link stays as it was
    assert nb["cells"][1]["source"] == ["x = '../figures/shot_joints.png'"]  # code is never touched
    once = copy.deepcopy(nb)
    assert execute_notebooks.embed_figures(nb) == 2 and nb == once


def test_the_metadata_is_what_jupyterlab_writes():
    nb = {"metadata": {"kernelspec": {"display_name": "Python 3", "language": "python", "name": "python3"},
                       "widgets": {execute_notebooks.WIDGET_STATE: {"state": {}, "version_major": 2, "version_minor": 1}}}}
    execute_notebooks.clean_metadata(nb)
    assert nb["metadata"]["kernelspec"]["display_name"] == "Python 3 (ipykernel)"
    assert nb["metadata"]["widgets"][execute_notebooks.WIDGET_STATE]["version_minor"] == 0


def test_snapshots_follow_the_output_that_holds_each_3d_view():
    state = {"b0": {"state": {"children": ["IPY_MODEL_aa", "IPY_MODEL_c1"]}}, "aa": {"state": {}},
             "c1": {"state": {"children": ["IPY_MODEL_b0", "IPY_MODEL_d2"]}}, "d2": {"state": {}}, "ee": {"state": {}}}
    assert execute_notebooks._models_below(state, "b0") == ["b0", "aa", "c1", "d2"]  # in display order, once each
