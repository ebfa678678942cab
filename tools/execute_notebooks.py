"""Re-execute the course notebooks so that they open clean in every front end.

    python tools/execute_notebooks.py                 # all notebooks in notebooks/
    python tools/execute_notebooks.py 00_start_here 01_forward_kinematics
    python tools/execute_notebooks.py --folder DIR    # the notebooks of another folder (e.g. a copy)

For each notebook, in place:

1. Figures: every markdown image ``../figures/NAME.png`` (or an ``attachment:NAME.png`` made earlier)
   becomes a cell attachment holding the bytes of ``figures/NAME.png``, so the image shows whether the
   server starts in the repository, in ``notebooks/`` or on a host that serves no file (Colab).
2. Execution: every cell runs in a fresh ``python3`` kernel in the notebook's folder, in class mode (full
   sweeps) with the server-less 3D view (``BASKETBRO_VIEWER=static``); the widgets' state is saved, so
   sliders, buttons and texts render before any cell runs.
3. Snapshots: each 3D view (``MeshcatView``) is rendered by headless Chromium from the scene it showed at
   the end of the run, and its PNG is stored as an output right after the view's output.
4. Metadata: the kernelspec and the widget-state header are written as JupyterLab writes them, so
   opening a notebook does not mark it modified.

Running it twice gives the same notebook up to widget ids and timings (idempotent). Needs nbclient,
nbformat (the ``test`` extra) and Chromium (``apt install chromium``); without Chromium the snapshots
are left out and the tool says so.
"""

from __future__ import annotations

import argparse
import base64
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
FIGURES = REPO / "figures"
#: What JupyterLab 4 writes for the venv's kernel and for the widget state (ipywidgets 8).
KERNELSPEC = {"display_name": "Python 3 (ipykernel)", "language": "python", "name": "python3"}
WIDGET_STATE = "application/vnd.jupyter.widget-state+json"
VIEW_MODEL = "application/vnd.jupyter.widget-view+json"
SNAPSHOT_SIZE = (720, 405)  # px, the 16:9 frame each 3D view's snapshot is rendered in
SNAPSHOT_BUDGET_MS = 6400  # virtual time into the page's animation: a default throw's ball is in flight
_IMAGE = re.compile(r"!\[([^\]]*)\]\((?:\.\./figures/|attachment:)([\w.-]+\.png)\)")

#: Run in the kernel after the last cell: write the page of every live 3D view, keyed by its widget id.
_DUMP_VIEWS = """
import json as _json, pathlib as _pathlib
from basketbro_edu.viz.viewer import MeshcatView as _MeshcatView
_pages = {{}}
for _id, _view in list(_MeshcatView.views.items()):
    _path = _pathlib.Path({folder!r}) / f"{{_id}}.html"
    _path.write_text(_view.window.get_scene(), encoding="utf-8")
    _pages[_id] = str(_path)
print(_json.dumps(_pages))
"""


def embed_figures(nb: dict, figures: Path = FIGURES) -> int:
    """Turn each markdown figure reference into an attachment of ``figures/NAME.png``; return how many."""
    count = 0
    for cell in nb["cells"]:
        if cell["cell_type"] != "markdown":
            continue
        source = "".join(cell["source"])
        names = [name for _, name in _IMAGE.findall(source) if (figures / name).exists()]
        if not names:
            continue
        source = _IMAGE.sub(lambda m: f"![{m.group(1)}](attachment:{m.group(2)})"
                            if (figures / m.group(2)).exists() else m.group(0), source)
        cell["source"] = source.splitlines(keepends=True)
        attachments = cell.setdefault("attachments", {})
        for name in names:
            attachments[name] = {"image/png": base64.b64encode((figures / name).read_bytes()).decode("ascii")}
            count += 1
    return count


def _models_below(state: dict, model_id: str) -> list:
    """Ids of the widget models reachable from ``model_id`` in a saved widget state, in display order."""
    seen = []

    def visit(current):
        if current in seen or current not in state:
            return
        seen.append(current)
        for child in re.findall(r"IPY_MODEL_([0-9a-f]+)", json.dumps(state[current].get("state", {}))):
            visit(child)

    visit(model_id)
    return seen


def execute(nb: dict, folder: Path, timeout: int = 1800) -> dict:
    """Run every cell of ``nb`` in ``folder``; return {view model id: page path} of the 3D views at the end."""
    import nbformat
    from nbclient import NotebookClient

    pages = Path(tempfile.mkdtemp(prefix="basketbro-views-"))
    node = nbformat.reads(json.dumps(nb), as_version=4)
    node.cells.append(nbformat.v4.new_code_cell(_DUMP_VIEWS.format(folder=str(pages))))
    # The kernel inherits this process's environment: class mode, the server-less view, this repository's package.
    for name in ("BASKETBRO_UNDER_TEST", "MPLBACKEND"):
        os.environ.pop(name, None)
    os.environ["BASKETBRO_VIEWER"] = "static"
    os.environ["PYTHONPATH"] = os.pathsep.join(filter(None, [str(REPO), os.environ.get("PYTHONPATH", "")]))
    client = NotebookClient(node, timeout=timeout, kernel_name="python3", store_widget_state=True,
                            resources={"metadata": {"path": str(folder)}})
    client.execute()
    dump = node.cells.pop()
    text = "".join(o.get("text", "") for o in dump.outputs if o.get("output_type") == "stream")
    nb.clear()
    nb.update(json.loads(nbformat.writes(node)))
    return json.loads(text.strip().splitlines()[-1]) if text.strip() else {}


def screenshot(chromium: str, page: Path, png: Path, budget_ms: int, profile: Path, *, size=(800, 600),
               timeout: float = 90) -> str:
    """Render ``page`` in headless Chromium after ``budget_ms`` of virtual time into ``png``; return its console log.

    Chromium runs in its own process group with a fresh profile and no network, and every process of it
    is ended before this returns.
    """
    command = [
        chromium, "--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
        "--disable-background-networking", "--disable-component-update", "--disable-sync",
        "--disable-default-apps", "--no-first-run", "--no-default-browser-check", "--mute-audio",
        f"--user-data-dir={profile}", f"--window-size={size[0]},{size[1]}", f"--virtual-time-budget={budget_ms}",
        f"--screenshot={png}", "--enable-logging=stderr", "--v=0", page.as_uri(),
    ]
    proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)  # its own group, so every helper process can be ended
    try:
        _, log = proc.communicate(timeout=timeout)
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.wait()
    if not png.exists():
        raise RuntimeError(f"Chromium wrote no screenshot (exit {proc.returncode}):\n{log[-2000:]}")
    return log


def snapshot(page: Path, png: Path, chromium: str) -> bytes:
    """The PNG of ``page`` as a snapshot of its 3D view (about 20 KB: flat colours compress well)."""
    import PIL.Image

    profile = Path(tempfile.mkdtemp(prefix="basketbro-chromium-"))
    try:
        screenshot(chromium, page, png, SNAPSHOT_BUDGET_MS, profile, size=SNAPSHOT_SIZE)
    finally:
        shutil.rmtree(profile, ignore_errors=True)
    out = png.with_suffix(".small.png")
    PIL.Image.open(png).convert("RGB").save(out, optimize=True)  # no alpha channel: smaller
    return out.read_bytes()


def add_snapshots(nb: dict, pages: dict, chromium: str | None) -> int:
    """After each output that shows 3D views, store one PNG snapshot per view; return how many."""
    state = nb.get("metadata", {}).get("widgets", {}).get(WIDGET_STATE, {}).get("state", {})
    if chromium is None or not pages:
        return 0
    count = 0
    for cell in nb["cells"]:
        outputs = []
        for output in cell.get("outputs", []):
            outputs.append(output)
            view = output.get("data", {}).get(VIEW_MODEL)
            if not view:
                continue
            for model_id in (m for m in _models_below(state, view["model_id"]) if m in pages):
                png = snapshot(Path(pages[model_id]), Path(pages[model_id]).with_suffix(".png"), chromium)
                outputs.append({"output_type": "display_data", "metadata": {"basketbro": "3D view snapshot"},
                                "data": {"image/png": base64.b64encode(png).decode("ascii"),
                                         "text/plain": "Snapshot of the 3D view (run the cell to see it live)"}})
                count += 1
        if "outputs" in cell:
            cell["outputs"] = outputs
    return count


def clean_metadata(nb: dict):
    """The kernelspec and the widget-state header as JupyterLab writes them."""
    nb["metadata"]["kernelspec"] = dict(KERNELSPEC)
    widgets = nb["metadata"].get("widgets", {}).get(WIDGET_STATE)
    if widgets is not None:
        widgets["version_major"], widgets["version_minor"] = 2, 0


def write(nb: dict, path: Path):
    with open(path, "w", encoding="utf-8") as f:
        json.dump(nb, f, indent=1, sort_keys=True, ensure_ascii=False)
        f.write("\n")


def process(path: Path, *, run: bool = True, chromium: str | None = None) -> str:
    """Apply every step to the notebook at ``path`` (in place); return a one-line summary."""
    nb = json.loads(path.read_text(encoding="utf-8"))
    figures = embed_figures(nb)
    pages = execute(nb, path.parent) if run else {}
    snapshots = add_snapshots(nb, pages, chromium)
    clean_metadata(nb)
    write(nb, path)
    for folder in {Path(page).parent for page in pages.values()}:
        shutil.rmtree(folder, ignore_errors=True)
    size = path.stat().st_size
    return f"{path.name}: {figures} figure(s) embedded, {snapshots} 3D snapshot(s), {size / 1e6:.2f} MB"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("names", nargs="*", help="notebook names (with or without .ipynb); default: all")
    parser.add_argument("--folder", type=Path, default=REPO / "notebooks", help="where the notebooks are")
    parser.add_argument("--no-run", action="store_true", help="only embed the figures and fix the metadata")
    args = parser.parse_args(argv)
    names = [n if n.endswith(".ipynb") else f"{n}.ipynb" for n in args.names]
    paths = [args.folder / n for n in names] if names else sorted(args.folder.glob("[0-9][0-9]_*.ipynb"))
    missing = [str(p) for p in paths if not p.exists()]
    if missing:
        parser.error(f"no such notebook: {', '.join(missing)}")
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None and not args.no_run:
        print("Chromium not found: the 3D views get no snapshot (apt install chromium)", file=sys.stderr)
    for path in paths:
        print(process(path, run=not args.no_run, chromium=chromium), flush=True)


if __name__ == "__main__":
    main()
