"""The basketbro command line: what it prints, what it writes, how it refuses bad arguments."""

import re
import subprocess
import sys

import pytest

from basketbro_edu.cli import main


def test_ik_prints_the_solution_its_reason_and_the_alternatives(capsys):
    assert main(["ik", "1.0", "0.5", "1.2"]) == 0
    out = capsys.readouterr().out
    assert "converged" in out
    assert "the prismatic interval: any d in [0.000, 1.640] m" in out
    for branch in ("elbow down", "elbow up", "flipped pan, elbow down", "flipped pan, elbow up"):
        assert branch in out


def test_ik_of_a_target_outside_the_locked_workspace_says_so(capsys):
    assert main(["ik", "2.5", "0", "0", "--lock-prismatic"]) == 1
    out = capsys.readouterr().out
    assert "unreachable" in out and "|p| > 2 m" in out


@pytest.mark.parametrize("argv", [["ik", "1", "2", "x"], ["ik", "1", "nan", "0"], ["ik", "1", "2"],
                                  ["shoot", "--hoop", "1", "2", "inf"], ["shoot", "--strategy", "lucky"]])
def test_bad_arguments_exit_with_code_2_and_a_message(argv, capsys):
    try:
        code = main(argv)
    except SystemExit as stop:  # argparse's own refusals
        code = stop.code
    assert code == 2
    err = capsys.readouterr().err
    assert err.strip() and "Traceback" not in err


def test_shoot_plans_simulates_and_writes_the_plot_and_the_page(tmp_path, capsys):
    assert main(["shoot", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "plan: feasible; expected outcome made" in out and "Outcome: MADE" in out
    assert (tmp_path / "joints.png").stat().st_size > 10_000
    page = (tmp_path / "shot.html").read_text()
    assert page.lstrip().lower().startswith("<!doctype html>")
    external = re.findall(r"""(?:src|href)\s*=\s*["']?(?:https?:)?//""", page)
    assert not external, "the page must not load anything from outside"


def test_shoot_from_outside_the_workspace_explains_what_to_move(tmp_path, capsys):
    assert main(["shoot", "--release", "0", "0", "6", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "Outcome: UNREACHABLE" in out and "move it closer" in out


def test_python_dash_m_runs_the_same_command():
    run = subprocess.run([sys.executable, "-m", "basketbro_edu", "ik", "0", "0", "9"],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 1 and "unreachable" in run.stdout


@pytest.mark.parametrize("command", ["shoot", "figures"])
def test_an_output_folder_that_cannot_be_made_is_a_usage_error(command, tmp_path, capsys):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    assert main([command, "--out", str(blocker)]) == 2
    captured = capsys.readouterr()
    assert "--out must name a folder" in captured.err and "Outcome" not in captured.out


def test_help_shows_the_default_scene_as_numbers_a_user_would_type(capsys):
    with pytest.raises(SystemExit):
        main(["shoot", "--help"])
    out = capsys.readouterr().out
    assert "default: 0.8 0 1.2" in out and "float64" not in out


def test_exercises_writes_the_student_versions_and_the_key(tmp_path, capsys):
    student, key = tmp_path / "student", tmp_path / "key"
    assert main(["exercises", "--student", str(student), "--key", str(key)]) == 0
    out = capsys.readouterr().out
    assert "student versions of 10 notebooks" in out and "instructor's key of 10 notebooks" in out
    assert len(list(student.glob("*.ipynb"))) == len(list(key.glob("*.ipynb"))) == 10
    assert 'raise NotImplementedError(\\"your code here\\")' in (student / "01_forward_kinematics.ipynb").read_text()


@pytest.mark.parametrize("argv", [["exercises"], ["exercises", "--student", "x", "--notebooks", "no/such/folder"]])
def test_exercises_without_a_folder_is_a_usage_error(argv, capsys):
    assert main(argv) == 2
    assert "Traceback" not in capsys.readouterr().err


def test_shoot_says_when_the_throw_was_quickened(tmp_path, capsys):
    assert main(["shoot", "--release", "-0.3", "0.1", "-0.1", "--hoop", "8.4", "0", "2.8", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "throw and follow-through quickened to" in out and "Outcome: MADE" in out
    assert main(["shoot", "--out", str(tmp_path)]) == 0
    assert "quickened" not in capsys.readouterr().out  # the default shot keeps 0.25 s
