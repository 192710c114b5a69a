"""A small in-process fuzz of the command (issue 12; INTERFACE.md section 3's
exit codes): a mutated domain, plan, certificate or zone counterexample
gives exit 0, 1, 2 or 4, never an internal error (3) nor a traceback, and a
bad domain or plan is told at ``file:line:col``.

Derandomized (the same examples every run), so it cannot flake; the larger
out-of-process run, with odd command lines too, is
``benchmarks/fuzz_inputs.py``.
"""

from __future__ import annotations

import json
import re
import shutil
import tempfile
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from circa_verify.cli import main

ROOT = Path(__file__).resolve().parent.parent
LOCATED = re.compile(r":\d+:\d+: error:")
TOKENS = ("(", ")", "((", "))", ":", "[seconds]", "[ms]", "1e5000", "1" + "0" * 300, "-1", "0", "T", "nil",
          "lumière", "\ufeff", "\r\n", "\t", "\x00", "\xff", "PRECONDS:", "ONE-OF", "NOT", "FAILURE", "[", "]",
          "{", "}", "- ", "&a", "*a", "!!binary", "---", "'", '"', "\\", "#", ",", "when:", "do:", "loop:")
JSON_VALUES = st.one_of(st.none(), st.booleans(), st.integers(-10, 10), st.sampled_from([10 ** 150, 1.5, "", "x",
                                                                                          "1/0", "-5/3", [], {}]))


def mutate_text(data: bytes, draw) -> bytes:
    """One byte- or token-level change of ``data``."""
    kind = draw(st.sampled_from(["delete", "duplicate", "insert-bytes", "insert-token", "truncate", "crlf"]))
    i = draw(st.integers(0, len(data)))
    j = min(len(data), i + draw(st.integers(1, 30)))
    if kind == "delete":
        return data[:i] + data[j:]
    if kind == "duplicate":
        return data[:j] + data[i:j] + data[j:]
    if kind == "insert-bytes":
        return data[:i] + draw(st.binary(min_size=1, max_size=6)) + data[i:]
    if kind == "insert-token":
        return data[:i] + draw(st.sampled_from(TOKENS)).encode("utf-8", "surrogateescape") + data[i:]
    if kind == "truncate":
        return data[:i]
    return data.replace(b"\n", b"\r\n")


def mutate_json(data: bytes, draw) -> bytes:
    """One structural change of a JSON document: a field given a wrong value,
    deleted, or an unknown one added."""
    value = json.loads(data)
    paths, queue = [], [((), value)]
    while queue:
        path, node = queue.pop()
        paths.append(path)
        children = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
        queue.extend((path + (key,), child) for key, child in children)
    path = draw(st.sampled_from(sorted(paths[1:], key=repr)))
    parent = value
    for key in path[:-1]:
        parent = parent[key]
    kind = draw(st.sampled_from(["replace", "delete", "add"]))
    if kind == "replace":
        parent[path[-1]] = draw(JSON_VALUES)
    elif kind == "delete":
        del parent[path[-1]]
    elif isinstance(parent, dict):
        parent["unknown"] = draw(JSON_VALUES)
    return json.dumps(value, indent=1).encode()


@st.composite
def mutated_runs(draw):
    """(the mutated file's name, its new bytes, the command line, whether the
    file is one a user writes: its errors must be located)."""
    target = draw(st.sampled_from(["domain", "plan", "certificate", "counterexample"]))
    if target == "domain":
        argv = draw(st.sampled_from([["lint", "models/rover.circa"], ["models/rover.yaml", "--no-cert"]]))
        name = "models/rover.circa"
    elif target == "plan":
        argv = draw(st.sampled_from([["models/rover.yaml", "--no-cert"], ["models/rover.yaml", "--no-cert", "--engine",
                                                                          "zone"], ["taps", "models/rover.yaml"]]))
        name = "models/rover.yaml"
    elif target == "certificate":
        argv, name = ["check", "proofs/rover.cert.json"], "proofs/rover.cert.json"
    else:
        argv, name = ["check", "cex.json"], "cex.json"
    original = (ROOT / name).read_bytes() if target != "counterexample" else _counterexample()
    structural = target in ("certificate", "counterexample") and draw(st.booleans())
    data = mutate_json(original, draw) if structural else mutate_text(original, draw)
    return name, data, argv, target in ("domain", "plan")


_CEX: list[bytes] = []


def _counterexample() -> bytes:
    """The zone counterexample of models/rover-slow.yaml, made once."""
    if not _CEX:
        with tempfile.TemporaryDirectory() as folder:
            out = Path(folder, "cex.json")
            if main([str(ROOT / "models/rover-slow.yaml"), "--engine", "zone", "--format", "json", "--no-cert",
                     "-o", str(out), "--quiet"]) != 1:
                raise RuntimeError("models/rover-slow.yaml no longer violates under the zone engine")
            data = json.loads(out.read_text())
            data["plan"] = "models/rover-slow.yaml"
            _CEX.append(json.dumps(data, indent=2).encode())
    return _CEX[0]


@settings(max_examples=50, derandomize=True, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(mutated_runs())
def test_mutated_inputs_give_a_verdict_or_located_bad_input(capsys, monkeypatch, run):
    name, data, argv, user_file = run
    with tempfile.TemporaryDirectory() as folder:
        for shipped in ("models/rover.circa", "models/rover.yaml", "models/rover-slow.yaml", "proofs/rover.cert.json"):
            Path(folder, shipped).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy(ROOT / shipped, Path(folder, shipped))
        Path(folder, name).write_bytes(data)
        monkeypatch.chdir(folder)
        capsys.readouterr()
        code = main(argv + ["--timeout", "20"])
        err = capsys.readouterr().err
    assert code in (0, 1, 2, 4), err
    assert "Traceback" not in err and "internal error" not in err, err
    if code == 2 and user_file:
        assert LOCATED.search(err), err


# -- regressions the out-of-process fuzz (benchmarks/fuzz_inputs.py) found ----

LONG_NAME = "x" * 300   # longer than a file name may be (ENAMETOOLONG): exit 3 before


def _rover(folder: Path) -> None:
    for shipped in ("models/rover.circa", "models/rover.yaml", "proofs/rover.cert.json"):
        Path(folder, shipped).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(ROOT / shipped, Path(folder, shipped))


def test_a_too_long_plan_name_for_check_is_bad_input(tmp_path, monkeypatch, capsys):
    _rover(tmp_path)
    monkeypatch.chdir(tmp_path)
    assert main(["check", "proofs/rover.cert.json", "--plan", LONG_NAME]) == 2
    err = capsys.readouterr().err
    assert "no such plan file" in err and "internal error" not in err


def test_a_too_long_output_name_for_export_is_bad_input(tmp_path, monkeypatch, capsys):
    _rover(tmp_path)
    monkeypatch.chdir(tmp_path)
    for to in ("tchecker", "uppaal"):
        assert main(["export", "models/rover.yaml", "--to", to, "-o", LONG_NAME]) == 2
        err = capsys.readouterr().err
        assert "-o: cannot write" in err and "too long" in err and "internal error" not in err


def test_a_too_long_path_inside_a_certificate_is_bad_input(tmp_path, monkeypatch, capsys):
    _rover(tmp_path)
    monkeypatch.chdir(tmp_path)
    for role in ("domain", "plan"):
        data = json.loads((ROOT / "proofs/rover.cert.json").read_text())
        data["files"][role]["path"] = LONG_NAME
        Path("proofs/long.cert.json").write_text(json.dumps(data))
        assert main(["check", "proofs/long.cert.json"]) == 1
        out = capsys.readouterr().out
        assert f"INVALID: stale: the {role} file" in out and "does not exist" in out


def test_a_too_long_plan_name_inside_a_counterexample_is_bad_input(tmp_path, monkeypatch, capsys):
    _rover(tmp_path)
    monkeypatch.chdir(tmp_path)
    data = json.loads(_counterexample())
    data["plan"] = LONG_NAME
    Path("cex.json").write_text(json.dumps(data))
    assert main(["check", "cex.json"]) == 2
    err = capsys.readouterr().err
    assert "which is not found" in err and "internal error" not in err


def test_an_export_constant_too_large_is_located_where_it_was_written(tmp_path, monkeypatch, capsys):
    _rover(tmp_path)
    monkeypatch.chdir(tmp_path)
    plan = Path("models/rover.yaml")
    plan.write_text(plan.read_text() + "schedule:\n  test-time: 1e40s\n")
    line = plan.read_text().splitlines().index("schedule:") + 1
    assert main(["export", "models/rover.yaml", "--to", "tchecker", "-o", "out.tck"]) == 2
    err = capsys.readouterr().err
    assert f"models/rover.yaml:{line}:1: error: cannot export" in err
    assert "a response bound of the controller" in err and "beyond the" in err


def test_an_export_delay_too_large_is_located_at_its_transition(tmp_path, monkeypatch, capsys):
    _rover(tmp_path)
    monkeypatch.chdir(tmp_path)
    domain = Path("models/rover.circa")
    text = domain.read_text()
    assert "MIN-DELAY: 1.5 [seconds]" in text
    domain.write_text(text.replace("MIN-DELAY: 1.5 [seconds]", "MIN-DELAY: 1e15 [seconds]"))
    line = next(n for n, t in enumerate(text.splitlines(), 1) if t.startswith("TEMPORAL collision"))
    assert main(["export", "models/rover.yaml", "--to", "uppaal", "-o", "out.xml"]) == 2
    err = capsys.readouterr().err
    assert f"models/rover.circa:{line}:1: error: cannot export" in err and "a delay of collision" in err
