"""Student versions of the notebooks, from the instructor's notebooks themselves (one source, no second copy).

The instructor's notebooks hold the solutions between ``### BEGIN SOLUTION`` and ``### END SOLUTION`` (nbgrader's
markers) and the answers to every "Try this" prompt in cells tagged ``answers``. ``student_notebook`` does what
nbgrader's ``ClearSolutions`` and ``ClearOutput`` preprocessors do, with this course's stubs:

- every solution region becomes ``raise NotImplementedError("your code here")``, indented like the markers, so the
  function still parses and its check reports "not yet";
- every markdown cell marked as an nbgrader solution (the "Try this" answers) becomes ``YOUR ANSWER HERE``;
- the ``# NBVAL_CHECK_OUTPUT`` markers of the exercise cells go (they pin the instructor's passing checks);
- every output and execution count is cleared.

``instructor_key`` opens the answers (``<details open>``) and keeps everything else. ``write_versions`` writes either
for a folder of notebooks; the command line is ``basketbro exercises --student DIR [--key DIR]``.
``nbgrader generate_assignment`` works on the same source with ``NBGRADER_CONFIG`` below (README, "For instructors").
"""

from __future__ import annotations

import copy
import json
import re
from pathlib import Path

#: The markers, as nbgrader finds them: any line that contains one (``### BEGIN SOLUTION`` in a code cell).
BEGIN = "BEGIN SOLUTION"
END = "END SOLUTION"
CODE_STUB = 'raise NotImplementedError("your code here")'
TEXT_STUB = "YOUR ANSWER HERE"
EXERCISE_TAG = "exercise"
ANSWERS_TAG = "answers"
_NBVAL_MARK = "# NBVAL_CHECK_OUTPUT"

#: The nbgrader settings that make ``nbgrader generate_assignment`` write the same student version.
NBGRADER_CONFIG = f"""c = get_config()
c.ClearSolutions.code_stub = {{"python": {CODE_STUB!r}}}
c.ClearSolutions.text_stub = {TEXT_STUB!r}
"""


def _source(cell) -> str:
    source = cell.get("source", "")
    return "".join(source) if isinstance(source, list) else source


def clear_solutions(source: str, stub: str = CODE_STUB) -> str:
    """Replace every region between the markers (the marker lines included) by ``stub``, indented like the marker.

    >>> print(clear_solutions("def f(x):\\n    ### BEGIN SOLUTION\\n    return 2 * x\\n    ### END SOLUTION\\n"))
    def f(x):
        raise NotImplementedError("your code here")
    <BLANKLINE>
    """
    lines = source.split("\n")
    out, inside = [], False
    for line in lines:
        if BEGIN in line:
            if inside:
                raise ValueError(f"a {BEGIN!r} inside another solution region")
            inside = True
            indent = line[: len(line) - len(line.lstrip())]
            out.extend(indent + stub_line for stub_line in stub.split("\n"))
        elif END in line:
            if not inside:
                raise ValueError(f"an {END!r} without its {BEGIN!r}")
            inside = False
        elif not inside:
            out.append(line)
    if inside:
        raise ValueError(f"a {BEGIN!r} without its {END!r}")
    return "\n".join(out)


def _tags(cell):
    return cell.get("metadata", {}).get("tags", [])


def _is_solution(cell) -> bool:
    return bool(cell.get("metadata", {}).get("nbgrader", {}).get("solution", False))


def student_notebook(notebook: dict) -> dict:
    """The student version of one notebook (a dict as json.load gives it); the argument is left unchanged."""
    nb = copy.deepcopy(notebook)
    for cell in nb["cells"]:
        source = _source(cell)
        if cell["cell_type"] == "code":
            if BEGIN in source:
                source = clear_solutions(source)
            elif _is_solution(cell):
                source = CODE_STUB
            if EXERCISE_TAG in _tags(cell):
                source = re.sub(rf"^{re.escape(_NBVAL_MARK)}[^\n]*\n", "", source, flags=re.M)
            cell["outputs"] = []
            cell["execution_count"] = None
        elif cell["cell_type"] == "markdown":
            if BEGIN in source:
                source = clear_solutions(source, TEXT_STUB)
            elif _is_solution(cell) or ANSWERS_TAG in _tags(cell):
                source = TEXT_STUB
        cell["source"] = source
    nb.get("metadata", {}).pop("widgets", None)  # saved widget state belongs to the executed instructor version
    return nb


def instructor_key(notebook: dict) -> dict:
    """The instructor's key: the notebook as it is, with every "Try this" answer shown open."""
    nb = copy.deepcopy(notebook)
    for cell in nb["cells"]:
        if cell["cell_type"] == "markdown" and ANSWERS_TAG in _tags(cell):
            cell["source"] = _source(cell).replace("<details>", "<details open>")
    return nb


def write_versions(source_dir, out_dir, version: str = "student") -> list:
    """Write the ``version`` ("student" or "key") of every notebook in ``source_dir`` to ``out_dir``; the paths."""
    make = {"student": student_notebook, "key": instructor_key}
    if version not in make:
        raise ValueError(f"version must be 'student' or 'key', got {version!r}")
    source_dir, out_dir = Path(source_dir), Path(out_dir)
    notebooks = sorted(source_dir.glob("*.ipynb"))
    if not notebooks:
        raise ValueError(f"no notebooks (*.ipynb) in {source_dir}")
    if out_dir.resolve() == source_dir.resolve():
        raise ValueError(f"write the {version} versions to another folder than the source notebooks ({source_dir})")
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for path in notebooks:
        nb = make[version](json.loads(path.read_text(encoding="utf-8")))
        target = out_dir / path.name
        target.write_text(json.dumps(nb, indent=1, sort_keys=True, ensure_ascii=False) + "\n", encoding="utf-8")
        written.append(target)
    return written
