"""An output path that cannot be written never costs the verdict (issue 12,
item 1; INTERFACE.md section 3): a violation owes no certificate, so a
missing certificate folder changes nothing for it; a verified plan whose
certificate or picture cannot be written prints its verdict, then the
located error (the plan's key with its line, or the option), and exits 2.
Nothing the user wrote is written over."""

from __future__ import annotations

import json
import os
import stat
import threading
from pathlib import Path

import pytest

from circa_verify.cli import main
from circa_verify.reports import output_files

VERIFIED = "domain: emergency.circa\ncontroller:\n  - when: {emergency: T}\n    do: push-emergency-button\n"


@pytest.fixture()
def tour(work: Path) -> Path:
    """The README's tour copied to a fresh folder: Figure 2 and its plan,
    whose certificate goes to ../proofs, a folder that does not exist."""
    folder = work / "tour"
    folder.mkdir()
    (folder / "fig2.circa").write_text((work / "fig2.circa").read_text())
    (folder / "plan.yaml").write_text(
        "domain: fig2.circa\ncontroller:\n  - when: {emergency: T, part-in-gripper: nil}\n"
        "    do: push-emergency-button\nschedule:\n  test-time: 500ms\n  loop: [0]\n"
        "certificate: ../proofs/fig2.cert.json\n")
    (folder / "verified.yaml").write_text(VERIFIED.replace("emergency.circa", "../emergency.circa")
                                          + "certificate: ../proofs/e.cert.json\n")
    assert not (work / "proofs").exists()
    return folder


def test_the_readme_tour_gives_its_verdict_in_a_fresh_folder(tour, capsys):
    # a violation owes no certificate: the missing folder changes nothing
    assert main([str(tour / "plan.yaml")]) == 1
    captured = capsys.readouterr()
    assert "VIOLATION" in captured.out and "Counterexample" in captured.out and "30 s" in captured.out
    assert "cannot write" not in captured.err and "error" not in captured.err


def test_a_verified_plan_whose_certificate_folder_is_missing(tour, capsys):
    plan = tour / "verified.yaml"
    assert main([str(plan)]) == 2
    captured = capsys.readouterr()
    assert f"{plan}: verified" in captured.out
    # located at the plan's certificate: key, with the line shown
    assert f"{plan}:5:14: error: certificate: cannot write" in captured.err
    assert "the folder" in captured.err and "does not exist" in captured.err
    assert "  certificate: ../proofs/e.cert.json" in captured.err and "--no-cert" in captured.err
    assert not (tour.parent / "proofs").exists()


def test_the_verdict_comes_before_the_error_in_every_format(tour, capsys):
    plan = tour / "verified.yaml"
    assert main([str(plan), "--format", "json"]) == 2
    captured = capsys.readouterr()
    assert json.loads(captured.out)["verdict"] == "verified"
    assert f"{plan}:5:14: error: certificate: cannot write" in captured.err


def test_one_unwritable_certificate_does_not_stop_the_other_plans(tour, work, capsys):
    (work / "ok.yaml").write_text(VERIFIED)
    assert main([str(tour / "verified.yaml"), str(work / "ok.yaml"), str(tour / "plan.yaml")]) == 2
    captured = capsys.readouterr()
    assert captured.out.count(": verified") == 2 and "VIOLATION" in captured.out
    assert captured.err.count("cannot write") == 1


def test_a_timeline_a_verified_plan_does_not_draw_is_not_an_error(work, capsys):
    (work / "ok.yaml").write_text(VERIFIED)
    assert main([str(work / "ok.yaml"), "--no-cert", "--timeline", str(work / "nodir" / "t.svg")]) == 0
    captured = capsys.readouterr()
    assert ": verified" in captured.out and "no timeline to draw" in captured.err


def test_a_violation_whose_timeline_cannot_be_written(work, capsys):
    assert main([str(work / "fig2.yaml"), "--timeline", str(work / "nodir" / "t.svg")]) == 2
    captured = capsys.readouterr()
    assert "VIOLATION" in captured.out
    assert "error: --timeline: cannot write" in captured.err and "nodir" in captured.err


def test_a_report_file_that_cannot_be_written_goes_to_standard_output(work, capsys):
    (work / "ok.yaml").write_text(VERIFIED)
    assert main([str(work / "ok.yaml"), "--no-cert", "-o", str(work / "nodir" / "r.txt")]) == 2
    captured = capsys.readouterr()
    assert ": verified" in captured.out and "error: --output: cannot write" in captured.err


def test_a_write_the_system_refuses_is_bad_input_not_an_internal_error(work, capsys, monkeypatch):
    def refused(path, text):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(output_files, "write_text_atomically", refused)
    (work / "ok.yaml").write_text(VERIFIED)
    assert main([str(work / "ok.yaml"), "--no-cert", "--dot", str(work / "g.dot")]) == 2
    captured = capsys.readouterr()
    assert ": verified" in captured.out
    assert "error: --dot: cannot write" in captured.err and "Permission denied" in captured.err
    assert "internal error" not in captured.err


def test_a_synthesized_plan_is_not_written_over_an_existing_file_without_force(work, capsys):
    existing = work / "mine.yaml"
    existing.write_text("# mine\n")
    assert main(["synth", str(work / "emergency.circa"), "-o", str(existing)]) == 2
    captured = capsys.readouterr()
    assert "PLAN FOUND" in captured.out and "exists already" in captured.err and "--force" in captured.err
    assert existing.read_text() == "# mine\n"


@pytest.mark.parametrize("force", [[], ["--force"]])
def test_taps_never_writes_over_its_input_plan(work, capsys, force):
    plan = work / "emergency.yaml"
    before = plan.read_bytes()
    assert main(["taps", str(plan), "-o", str(plan)] + force) == 2
    captured = capsys.readouterr()
    assert "TAP 0" in captured.out and "refusing to overwrite the input file" in captured.err
    assert plan.read_bytes() == before


def test_a_pipe_named_as_an_output_is_written_into_not_replaced(work, capsys):
    # -o /dev/stdout or --cert /dev/null must not put a file where the device was
    pipe = work / "pipe"
    os.mkfifo(pipe)
    received: list[str] = []
    reader = threading.Thread(target=lambda: received.append(pipe.read_text()), daemon=True)
    reader.start()
    (work / "ok.yaml").write_text(VERIFIED)
    assert main([str(work / "ok.yaml"), "--cert", str(pipe)]) == 0
    reader.join(timeout=10)
    assert stat.S_ISFIFO(os.stat(pipe).st_mode)
    assert received and json.loads(received[0])["files"]["plan"]["path"] == "ok.yaml"


def test_a_link_named_as_an_output_keeps_pointing_at_the_file_written(work, capsys):
    real = work / "real.txt"
    real.write_text("old\n")
    link = work / "link.txt"
    link.symlink_to(real)
    (work / "ok.yaml").write_text(VERIFIED)
    assert main([str(work / "ok.yaml"), "--no-cert", "-o", str(link)]) == 0
    assert link.is_symlink() and ": verified" in real.read_text()


@pytest.mark.parametrize("path", ["", "/", "."])
def test_an_export_to_a_path_that_names_no_file_is_bad_input(work, capsys, path):
    for to in ("uppaal", "tchecker"):
        assert main(["export", str(work / "emergency.yaml"), "--to", to, "-o", path, "--force"]) == 2
        err = capsys.readouterr().err
        assert "error: -o: " in err and "internal error" not in err
