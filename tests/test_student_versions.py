"""The student versions: generated from the instructor's notebooks, every check says "not yet", the rest still runs.

The instructor's notebooks themselves run under nbval, whose ``# NBVAL_CHECK_OUTPUT`` check cells pin "passed".
Here the student versions are written to a temporary folder and executed in one kernel each (nbclient), and
nbgrader's own ``ClearSolutions`` is run on the same source to show it writes the same student code.
"""

import json
import os
import re

import nbformat
import pytest
from nbclient import NotebookClient

from basketbro_edu.exercises import EXERCISES
from basketbro_edu.exercises.student import (BEGIN, CODE_STUB, END, NBGRADER_CONFIG, TEXT_STUB, instructor_key,
                                             student_notebook, write_versions)

from test_notebook_structure import NOTEBOOKS, NOTEBOOKS_DIR, _load, _source


def _tags(cell):
    return cell.get("metadata", {}).get("tags", [])


@pytest.fixture(scope="module")
def student_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("student")
    assert [p.name for p in write_versions(NOTEBOOKS_DIR, out)] == [p.name for p in NOTEBOOKS]
    return out


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_every_notebook_has_an_exercises_section_right_before_try_this(path):
    cells = _load(path)["cells"]
    marked = [k for k, c in enumerate(cells) if "exercise" in _tags(c)]
    assert marked, f"{path.name}: no exercise cells"
    assert marked == list(range(marked[0], marked[-1] + 1)), f"{path.name}: the exercise cells are not together"
    assert _source(cells[marked[0]]).startswith("## Exercises"), f"{path.name}: the section must open '## Exercises'"
    assert "## Try this" in _source(cells[marked[-1] + 1]), f"{path.name}: 'Try this' must follow the exercises"
    checks = [re.search(r'check\("(\w+)"', _source(c)) for c in cells if "exercise" in _tags(c)]
    names = [m.group(1) for m in checks if m]
    assert len(names) >= 2 and all(EXERCISES[n].notebook == path.name[:2] for n in names), names


def test_every_registered_exercise_is_asked_in_its_notebook():
    asked = {}
    for path in NOTEBOOKS:
        for cell in _load(path)["cells"]:
            for name in re.findall(r'check\("(\w+)"', _source(cell)):
                asked[name] = path.name[:2]
    assert asked == {name: e.notebook for name, e in EXERCISES.items()}


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_the_student_version_keeps_no_solution_no_answer_and_no_output(path, student_dir):
    source, student = _load(path), _load(student_dir / path.name)
    assert len(student["cells"]) == len(source["cells"])
    text = json.dumps(student)
    assert BEGIN not in text and END not in text
    for mine, theirs in zip(source["cells"], student["cells"]):
        if theirs["cell_type"] == "code":
            assert theirs["outputs"] == [] and theirs["execution_count"] is None
        if BEGIN in _source(mine):
            assert CODE_STUB in _source(theirs)
        if "answers" in _tags(mine):
            assert _source(theirs) == TEXT_STUB
        if "exercise" not in _tags(mine) and "answers" not in _tags(mine) and mine["cell_type"] == "code":
            assert _source(theirs) == _source(mine), "only exercise and answer cells change"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_the_student_version_runs_and_every_check_says_not_yet(path, student_dir):
    nb = nbformat.read(student_dir / path.name, as_version=4)
    NotebookClient(nb, timeout=600, kernel_name="python3",
                   resources={"metadata": {"path": str(student_dir)}}).execute()
    for cell in nb.cells:
        for output in cell.get("outputs", []):
            assert output["output_type"] != "error", f"{path.name}: {output.get('ename')}: {output.get('evalue')}"
            assert "Traceback" not in json.dumps(output), f"{path.name}: a traceback in {_source(cell)[:80]!r}"
        match = re.search(r'check\("(\w+)"', _source(cell))
        if match:
            printed = "".join(o.get("text", "") for o in cell.outputs if o["output_type"] == "stream")
            name = match.group(1)
            assert printed.startswith(f"[{name}] not yet: 0/"), printed
            assert "your code here" in printed


def test_the_key_opens_the_answers_and_keeps_the_solutions():
    for path in NOTEBOOKS:
        source = _load(path)
        key = instructor_key(source)
        for mine, theirs in zip(source["cells"], key["cells"]):
            if "answers" in _tags(mine):
                assert "<details open>" in _source(theirs)
            else:
                assert _source(theirs) == _source(mine)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_nbgrader_writes_the_same_student_code(path):
    """nbgrader's ClearSolutions, configured as the README says, clears exactly what student_notebook clears."""
    from nbgrader.preprocessors import ClearOutput, ClearSolutions
    from traitlets.config import Config

    config = Config()
    exec(NBGRADER_CONFIG, {"get_config": lambda: config})  # the README's nbgrader_config.py, as nbgrader reads it
    nb = nbformat.read(path, as_version=4)
    resources = {"language": "python"}
    for preprocessor in (ClearSolutions(config=config), ClearOutput(config=config)):
        nb, resources = preprocessor.preprocess(nb, resources)
    ours = student_notebook(_load(path))
    for theirs, mine in zip(nb.cells, ours["cells"]):
        expected = _source(mine)
        if "exercise" in _tags(mine):  # ours also drops the nbval marker that pins the instructor's passing check
            theirs_source = re.sub(r"^# NBVAL_CHECK_OUTPUT\n", "", theirs.source, flags=re.M)
        else:
            theirs_source = theirs.source
        assert theirs_source == expected


def test_nbgrader_generates_and_autogrades_with_partial_credit(tmp_path):
    """nbgrader's own commands on a two-exercise notebook cut from notebook 01: released, solved, graded."""
    import subprocess
    import sys

    from nbgrader.api import Gradebook

    cells = _load(NOTEBOOKS_DIR / "01_forward_kinematics.ipynb")["cells"]
    wanted = {"fk", "fk_check", "tip", "tip_check"}
    keep = [c for c in cells if c.get("id") == "exercises-setup"
            or c.get("metadata", {}).get("nbgrader", {}).get("grade_id") in wanted]
    assert len(keep) == 5
    source = dict(_load(NOTEBOOKS_DIR / "01_forward_kinematics.ipynb"), cells=keep)
    (tmp_path / "source" / "ex").mkdir(parents=True)
    (tmp_path / "source" / "ex" / "ex.ipynb").write_text(json.dumps(source), encoding="utf-8")
    (tmp_path / "nbgrader_config.py").write_text(NBGRADER_CONFIG, encoding="utf-8")

    # nbgrader runs its database migrations with the ``alembic`` command: the one beside this Python, activated or not
    env = {**os.environ, "PATH": os.pathsep.join([os.path.dirname(sys.executable), os.environ.get("PATH", "")])}

    def nbgrader(*args):
        done = subprocess.run([sys.executable, "-m", "nbgrader", *args], cwd=tmp_path, capture_output=True, text=True,
                              timeout=300, env=env)
        assert done.returncode == 0, done.stderr[-2000:]

    nbgrader("generate_assignment", "ex")
    released = _load(tmp_path / "release" / "ex" / "ex.ipynb")
    for cell in released["cells"]:  # the student solves the tip and gets fk wrong: Ry(+tilt), z of the wrong sign
        text = _source(cell)
        if "def tip_by_hand" in text:
            cell["source"] = text.replace(CODE_STUB, "return (1.0, 0.0, 1.0)")
        elif "def my_fk" in text:
            cell["source"] = text.replace(CODE_STUB, "return np.array([(1 + d) * np.cos(tilt) + np.cos(tilt + elbow), "
                                                     "0.0, -(1 + d) * np.sin(tilt) - np.sin(tilt + elbow)])")
    (tmp_path / "submitted" / "alice" / "ex").mkdir(parents=True)
    (tmp_path / "submitted" / "alice" / "ex" / "ex.ipynb").write_text(json.dumps(released), encoding="utf-8")
    nbgrader("autograde", "ex")
    with Gradebook(f"sqlite:///{tmp_path / 'gradebook.db'}") as gradebook:
        submission = gradebook.find_submission("ex", "alice")
        assert (submission.score, submission.max_score) == (EXERCISES["tip"].points,
                                                            EXERCISES["tip"].points + EXERCISES["fk"].points)
