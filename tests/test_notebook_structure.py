"""The teaching notebooks keep the shape of a lesson.

Every notebook in ``notebooks/`` opens with what you will learn, ends with things to try, pins at least one
teaching result for nbval (``# NBVAL_CHECK_OUTPUT``), offers a widget, is committed small and with clean
outputs; the notebooks where 3D helps most show the meshcat scene. nbval itself (``--nbval-lax``) re-runs
them; this file checks what nbval does not.
"""

import json
import re
from pathlib import Path

import pytest

NOTEBOOKS_DIR = Path(__file__).resolve().parents[1] / "notebooks"
NOTEBOOKS = sorted(NOTEBOOKS_DIR.glob("*.ipynb"))
#: The course: one notebook per prefix 00 to 09.
PREFIXES = [f"{k:02d}" for k in range(10)]
#: Notebooks that must show the arm in meshcat (the scene, a saved animation or Scene.animate).
MESHCAT_PREFIXES = ("00", "02", "03", "07", "08")
WIDGET_WORDS = ("ShotLab", "JointSliders", "interact", "ipywidgets")
MESHCAT_WORDS = ("Scene", "save_animation", "animate")
MAX_BYTES = 1_000_000


def _load(path):
    return json.loads(path.read_text(encoding="utf-8"))


def _source(cell):
    source = cell.get("source", "")
    return "".join(source) if isinstance(source, list) else source


def _code(notebook):
    return [_source(c) for c in notebook["cells"] if c["cell_type"] == "code"]


def _markdown(notebook):
    return [_source(c) for c in notebook["cells"] if c["cell_type"] == "markdown"]


def _outputs(notebook):
    for cell in notebook["cells"]:
        yield from cell.get("outputs", [])


def test_the_course_has_exactly_the_ten_notebooks():
    names = [path.name for path in NOTEBOOKS]
    prefixes = [name[:2] for name in names]
    assert all(re.fullmatch(r"0[0-9]_[a-z0-9_]+\.ipynb", name) for name in names), names
    assert sorted(prefixes) == PREFIXES, f"expected one notebook for each of {PREFIXES}, got {names}"


@pytest.fixture(params=NOTEBOOKS, ids=[path.stem for path in NOTEBOOKS])
def notebook(request):
    return request.param, _load(request.param)


def test_opens_with_what_you_will_learn(notebook):
    path, nb = notebook
    first = nb["cells"][0]
    assert first["cell_type"] == "markdown", f"{path.name}: the first cell must be markdown"
    assert "What you will learn" in _source(first), f"{path.name}: the first cell must say what you will learn"


def test_has_try_this_prompts(notebook):
    path, nb = notebook
    assert any("Try this" in text for text in _markdown(nb)), f"{path.name}: no 'Try this' markdown cell"


def test_pins_a_teaching_result(notebook):
    path, nb = notebook
    assert any(text.lstrip().startswith("# NBVAL_CHECK_OUTPUT") for text in _code(nb)), (
        f"{path.name}: no code cell starts with '# NBVAL_CHECK_OUTPUT'")


def test_uses_a_widget(notebook):
    path, nb = notebook
    code = "\n".join(_code(nb))
    assert any(word in code for word in WIDGET_WORDS), f"{path.name}: no widget ({', '.join(WIDGET_WORDS)})"


@pytest.mark.parametrize("path", [p for p in NOTEBOOKS if p.name[:2] in MESHCAT_PREFIXES],
                         ids=lambda p: p.stem)
def test_shows_meshcat_where_3d_helps(path):
    code = "\n".join(_code(_load(path)))
    assert any(word in code for word in MESHCAT_WORDS), f"{path.name}: no meshcat scene or animation"


def test_every_meshcat_notebook_is_there():
    present = {path.name[:2] for path in NOTEBOOKS}
    assert set(MESHCAT_PREFIXES) <= present, f"missing notebooks {sorted(set(MESHCAT_PREFIXES) - present)}"


def test_is_small(notebook):
    path, _ = notebook
    size = path.stat().st_size
    assert size < MAX_BYTES, f"{path.name} is {size} bytes; keep animation pages out of the notebook (< 1 MB)"


def test_committed_outputs_are_clean(notebook):
    path, nb = notebook
    outputs = list(_outputs(nb))
    assert outputs, f"{path.name}: commit the notebook executed, with its outputs"
    for output in outputs:
        text = json.dumps(output)
        assert output["output_type"] != "error", f"{path.name}: stored error output {text[:300]}"
        assert "Traceback" not in text, f"{path.name}: stored traceback {text[:300]}"
        assert " at 0x" not in text, f"{path.name}: stored object address {text[:300]}"
        assert str(NOTEBOOKS_DIR.parent) not in text, f"{path.name}: stored absolute path {text[:300]}"


def _numbered(text):
    """The numbers of the items of a markdown numbered list ("1. ...", "2. ..." at the start of a line)."""
    return [int(k) for k in re.findall(r"^\s{0,3}(\d+)\.\s", text, flags=re.MULTILINE)]


def _try_this_cells(nb):
    return [k for k, cell in enumerate(nb["cells"])
            if cell["cell_type"] == "markdown" and re.search(r"^#+\s*Try this", _source(cell), flags=re.MULTILINE)]


def test_every_try_this_prompt_has_an_answer(notebook):
    path, nb = notebook
    prefix = path.name[:2]
    for k in _try_this_cells(nb):
        prompts = _numbered(_source(nb["cells"][k]).split("Try this", 1)[1])
        assert prompts, f"{path.name}: the 'Try this' cell has no numbered prompts"
        assert k + 1 < len(nb["cells"]), f"{path.name}: no answers cell after 'Try this'"
        answers = nb["cells"][k + 1]
        text = _source(answers)
        assert answers["cell_type"] == "markdown", f"{path.name}: the cell after 'Try this' must be the answers"
        assert "answers" in answers["metadata"].get("tags", []), f"{path.name}: the answers cell is not tagged"
        grading = answers["metadata"].get("nbgrader", {})
        assert grading.get("solution") is True and grading.get("grade_id") == f"answers_{prefix}", (
            f"{path.name}: the answers cell needs nbgrader solution metadata with grade_id answers_{prefix}")
        assert "<details>" in text and "</details>" in text, f"{path.name}: answers must be collapsed in <details>"
        assert _numbered(text) == prompts, (
            f"{path.name}: prompts {prompts} but answers {_numbered(text)}: number the answers like the prompts")
