"""Fuzz the ``circa-verify`` command with bad and odd inputs (issue 12's
"Done when"; INTERFACE.md section 3's exit codes).

A script, not a test (STYLE.md, habit 8): it makes ``--count`` inputs from the
shipped models (``models/*.circa``, ``models/*.yaml``, ``proofs/*.cert.json``
and a zone counterexample written with ``--engine zone --format json`` for
``models/puma-slow.yaml``), byte by byte (deletions, duplications, random and
non-UTF-8 bytes, truncation, BOM, CRLF, tabs), token by token (swapped names,
huge, negative and zero numbers, unknown keys, wrong YAML/JSON types, deep
nesting, unicode names) and on the command line (missing, extra, unknown and
ill-valued options; directories, ``/dev/null``, missing folders, the input as
its own output), runs each through ``python -m circa_verify`` in a
subprocess with a timeout, and prints a table: per category the number of
cases and the exit codes seen, then every case that failed the contract:

- exit 3 (an internal error), or any exit status outside 0, 1, 2, 4;
- ``Traceback (most recent call last)`` on stderr;
- a hang (the timeout passed);
- bad input (exit 2) in a domain or plan the user wrote, told without
  ``file:line:col``.

Every case runs in its own folder under a temporary directory; nothing is
written into the repository. Run from the repository root, so that the
package imported is this tree's::

    /work/main/.venv/bin/python benchmarks/fuzz_inputs.py --seed 1 --count 400
"""

from __future__ import annotations

import argparse
import json
import os
import random
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MODELS = ROOT / "models"
PROOFS = ROOT / "proofs"
# small models keep each case near a second; the large ones appear a few times
SMALL = ("rover", "attitude", "reactor", "puma")
LARGE = ("cassini", "aircraft")
CEX_PLAN = "puma-slow"
LOCATED = re.compile(r":\d+:\d+: (error|warning):")
HARNESS_MEMORY = 4 << 30   # an address-space cap per case, to spare the shared machine


@dataclass
class Case:
    category: str
    argv: list[str]
    files: dict[str, bytes] = field(default_factory=dict)
    user_file: str | None = None     # a domain or plan the user wrote, mutated: its errors must be located
    note: str = ""


@dataclass
class Outcome:
    case: Case
    code: int | None
    seconds: float
    stderr: str

    def problems(self) -> list[str]:
        found = []
        if self.code is None:
            found.append("hang")
            return found
        if self.code not in (0, 1, 2, 4):
            found.append(f"exit {self.code}")
        if "Traceback (most recent call last)" in self.stderr:
            found.append("traceback")
        if self.code == 2 and self.case.user_file and not LOCATED.search(self.stderr):
            found.append("unlocated")
        return found


# -- the seed files --------------------------------------------------------

def model_files(name: str) -> dict[str, bytes]:
    """A model's domain, plan and certificate, laid out as in the repository
    (the certificate names ``../models/...``)."""
    files = {f"models/{name}.circa": (MODELS / f"{name}.circa").read_bytes(),
             f"models/{name}.yaml": (MODELS / f"{name}.yaml").read_bytes()}
    cert = PROOFS / f"{name}.cert.json"
    if cert.exists():
        files[f"proofs/{name}.cert.json"] = cert.read_bytes()
    return files


def plan_files(plan: str) -> dict[str, bytes]:
    """A plan of models/ and the domain it names."""
    text = (MODELS / f"{plan}.yaml").read_text()
    domain = re.search(r"^domain:\s*(\S+)", text, re.M).group(1)
    return {f"models/{plan}.yaml": text.encode(), f"models/{domain}": (MODELS / domain).read_bytes()}


def counterexample(python: list[str], env: dict[str, str], scratch: Path) -> bytes:
    """The zone counterexample of the violating plan, as ``--format json`` writes it."""
    folder = scratch / "seed-cex"
    write_files(folder, plan_files(CEX_PLAN))
    subprocess.run(python + [f"models/{CEX_PLAN}.yaml", "--engine", "zone", "--format", "json", "-o", "cex.json",
                             "--no-cert"], cwd=folder, env=env, capture_output=True, timeout=120)
    data = (folder / "cex.json").read_bytes()
    json.loads(data)
    return data


def write_files(folder: Path, files: dict[str, bytes]) -> None:
    for name, data in files.items():
        path = folder / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(data)


# -- mutations -------------------------------------------------------------

HUGE = ("1" + "0" * 5000, "1e5000", "1e99999999", "-1", "0", "-0.5", "1e30", "0.000000000000000000000000000000001",
        "99999999999999999999999999", "nan", "inf", "-inf", "1/0", "0x10", "1_000", "٣", "１２")
ODD_NAMES = ("lumière", "ünïcödé", "名前", "emergency\u200b", "a b", "", "T", "nil", "FAILURE", "x" * 300, "\u202ename")


def byte_mutation(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    n = len(data)
    kind = rng.choice(["delete", "duplicate", "random", "non-utf8", "truncate", "empty", "bom", "crlf", "tabs",
                       "nul", "cr-only", "flip"])
    i = rng.randrange(n + 1)
    j = min(n, i + rng.randint(1, 40))
    if kind == "delete":
        return data[:i] + data[j:], kind
    if kind == "duplicate":
        return data[:j] + data[i:j] * rng.randint(1, 3) + data[j:], kind
    if kind == "random":
        return data[:i] + bytes(rng.randrange(256) for _ in range(rng.randint(1, 8))) + data[i:], kind
    if kind == "non-utf8":
        return data[:i] + rng.choice([b"\xff", b"\xc3\x28", b"\xed\xa0\x80", b"\xfe\xfe", b"\x80"]) + data[i:], kind
    if kind == "truncate":
        return data[:i], kind
    if kind == "empty":
        return rng.choice([b"", b"\n", b"   \n\t\n", b"\xef\xbb\xbf"]), kind
    if kind == "bom":
        return b"\xef\xbb\xbf" + data, kind
    if kind == "crlf":
        return data.replace(b"\n", b"\r\n"), kind
    if kind == "cr-only":
        return data.replace(b"\n", b"\r"), kind
    if kind == "tabs":
        return re.sub(rb"(?m)^( +)", lambda m: b"\t" * max(1, len(m.group(1)) // 2), data), kind
    if kind == "nul":
        return data[:i] + b"\x00" + data[i:], kind
    if n == 0:
        return data, kind
    k = rng.randrange(n)
    return data[:k] + bytes([data[k] ^ (1 << rng.randrange(8))]) + data[k + 1:], kind


def domain_mutation(rng: random.Random, text: str) -> tuple[str, str]:
    """Token-level mutations of a ``.circa`` domain."""
    names = sorted(set(re.findall(r"\b[a-z][a-z0-9-]+\b", text)))
    numbers = [m for m in re.finditer(r"\b\d+(\.\d+)?\b", text)]
    kind = rng.choice(["swap-names", "huge-number", "huge-number", "unicode-name", "deep-nesting", "drop-paren",
                       "extra-paren", "duplicate-block", "keyword-case", "unknown-keyword", "no-unit", "bad-unit",
                       "many-features", "drop-block"])
    if kind == "swap-names" and len(names) >= 2:
        a, b = rng.sample(names, 2)
        return re.sub(rf"\b({re.escape(a)}|{re.escape(b)})\b", lambda m: b if m.group(1) == a else a, text), kind
    if kind == "huge-number" and numbers:
        m = rng.choice(numbers)
        return text[:m.start()] + rng.choice(HUGE) + text[m.end():], kind
    if kind == "unicode-name" and names:
        name = rng.choice(names)
        return re.sub(rf"\b{re.escape(name)}\b", rng.choice(ODD_NAMES), text, count=rng.randint(1, 3)), kind
    if kind == "deep-nesting":
        depth = rng.choice([200, 5000, 100000])
        at = text.find("PRECONDS:")
        at = at + len("PRECONDS:") if at >= 0 else 0
        return text[:at] + " " + "(" * depth + "a T" + ")" * depth + text[at:], kind
    if kind == "drop-paren":
        spots = [i for i, c in enumerate(text) if c in "()"]
        if spots:
            i = rng.choice(spots)
            return text[:i] + text[i + 1:], kind
    if kind == "extra-paren":
        i = rng.randrange(len(text) + 1)
        return text[:i] + rng.choice("()") + text[i:], kind
    blocks = [m for m in re.finditer(r"(?ms)^(EVENT|TEMPORAL|RELIABLE-TEMPORAL|ACTION)\b.*?(?=^\S|\Z)", text)]
    if kind == "duplicate-block" and blocks:
        m = rng.choice(blocks)
        return text + "\n" + m.group(0), kind
    if kind == "drop-block" and blocks:
        m = rng.choice(blocks)
        return text[:m.start()] + text[m.end():], kind
    if kind == "keyword-case":
        return re.sub(r"PRECONDS|POSTCONDS|MIN-DELAY", lambda m: rng.choice([m.group(0).lower(),
                                                                               m.group(0).replace("-", "_"),
                                                                               m.group(0) + "S"]), text), kind
    if kind == "unknown-keyword":
        return text.replace("POSTCONDS:", rng.choice(["POSTCOND:", "EFFECTS:", "POSTCONDS::", "POSTCONDS: :"]), 1), kind
    if kind == "no-unit":
        return re.sub(r"\[(seconds|ms|us)\]", "", text, count=1), kind
    if kind == "bad-unit":
        return re.sub(r"\[(seconds|ms|us)\]", rng.choice(["[hours]", "[]", "[seconds", "[-1 s]", "[secondz]"]),
                      text, count=1), kind
    if kind == "many-features":
        extra = "".join(f"EVENT flip-{i}\n  PRECONDS: ((f{i} nil))\n  POSTCONDS: ((f{i} T))\n"
                        for i in range(rng.choice([30, 80])))
        return text + "\n" + extra, kind
    return text + "\n)", "trailing-paren"


YAML_VALUES = ("[]", "{}", "null", "~", "true", "''", "-1", "0", "1e5000", "1" + "0" * 200, "-5s", "abc", "[1, [2]]",
               "!!binary aGVsbG8=", "!!python/object:os.system ls", "*undefined", "&a [*a]", ".inf", "0x1f",
               "2026-12-17", "{a: 1, a: 2}", "'\u00e9'", "|\n    multi\n    line")


def plan_mutation(rng: random.Random, text: str) -> tuple[str, str]:
    """Token-level mutations of a plan's YAML."""
    lines = text.splitlines(keepends=True)
    values = [i for i, line in enumerate(lines) if re.match(r"^\s*[-\w]+:\s*\S", line) and not line.lstrip().startswith("#")]
    kind = rng.choice(["wrong-value", "wrong-value", "unknown-key", "deep-nesting", "billion-laughs", "huge-index",
                       "negative-time", "zero-time", "huge-time", "swap-lines", "unicode-name", "duplicate-key",
                       "indent", "no-domain", "domain-is-dir", "tab-indent", "flow-style", "document-marks"])
    if kind == "wrong-value" and values:
        i = rng.choice(values)
        key = lines[i].split(":", 1)[0]
        lines[i] = f"{key}: {rng.choice(YAML_VALUES)}\n"
        return "".join(lines), kind
    if kind == "unknown-key":
        return text + rng.choice(["contoller: []\n", "extra: 1\n", "schedule:\n  tset-time: 1s\n", "reponse: {}\n",
                                  "? [complex, key]\n: 1\n"]), kind
    if kind == "deep-nesting":
        depth = rng.choice([150, 10000, 200000])
        return text + "extra: " + "[" * depth + "]" * depth + "\n", kind
    if kind == "billion-laughs":
        bomb = "a: &a [x, x, x, x, x, x, x, x, x]\n"
        for k in range(1, 9):
            prev = chr(ord("a") + k - 1)
            cur = chr(ord("a") + k)
            bomb += f"{cur}: &{cur} [" + ", ".join([f"*{prev}"] * 9) + "]\n"
        target = rng.choice(["controller", "schedule", "response"])
        if re.search(rf"(?m)^{target}:", text):
            text = re.sub(rf"(?ms)^{target}:.*?(?=^\S|\Z)", "", text)
        return bomb + text + f"{target}: *i\n", kind
    if kind == "huge-index":
        return re.sub(r"loop: \[[^\]]*\]", "loop: [" + rng.choice(["1" + "0" * 5000, "-1", "99", "0.5", "a"]) + "]",
                      text) + ("" if "loop:" in text else "schedule:\n  loop: [" + "9" * 150 + "]\n"), kind
    if kind in ("negative-time", "zero-time", "huge-time"):
        value = {"negative-time": rng.choice(["-1s", "-0.001", "-5ms"]), "zero-time": rng.choice(["0", "0s", "0ms"]),
                 "huge-time": rng.choice(["1e40s", "1e41", "1" + "0" * 5000 + "s", "99999999999999999999ms"])}[kind]
        if "test-time:" in text:
            return re.sub(r"test-time:\s*\S+", f"test-time: {value}", text), kind
        return text + f"schedule:\n  test-time: {value}\n", kind
    if kind == "swap-lines" and len(lines) > 2:
        i, j = rng.sample(range(len(lines)), 2)
        lines[i], lines[j] = lines[j], lines[i]
        return "".join(lines), kind
    if kind == "unicode-name":
        return re.sub(r"do: (\S+)", lambda m: "do: " + rng.choice(ODD_NAMES + (m.group(1).upper(),)), text, count=1), kind
    if kind == "duplicate-key":
        return text + rng.choice(["controller: []\n", "domain: other.circa\n", "certificate: x.json\n"]), kind
    if kind == "indent" and values:
        i = rng.choice(values)
        lines[i] = " " * rng.randint(1, 5) + lines[i]
        return "".join(lines), kind
    if kind == "no-domain":
        return re.sub(r"(?m)^domain:.*\n", "", text), kind
    if kind == "domain-is-dir":
        return re.sub(r"(?m)^domain:.*\n", rng.choice(["domain: .\n", "domain: /dev/null\n", "domain: /dev/zero\n",
                                                      "domain: nodir/x.circa\n", "domain: ''\n", "domain: /\n"]), text), kind
    if kind == "tab-indent":
        return text.replace("  ", "\t"), kind
    if kind == "flow-style":
        return "{" + text.replace("\n", " ") + "}", kind
    return "---\n" + text + rng.choice(["---\nmore: 1\n", "...\n", "--- |\n  x\n"]), "document-marks"


JSON_VALUES = (None, True, False, 0, -1, 10 ** 150, 1.5, -0.0, "", "x", "-1", "1/0", "1e5000", "NaN", [], {},
               [[[[]]]], {"unknown": 1}, "\u00e9\u540d", "0/1", "-5/3")


def json_paths(data, prefix=()):
    """Every path into a JSON value, breadth first, with a cap."""
    out, queue = [], [(prefix, data)]
    while queue and len(out) < 5000:
        path, value = queue.pop(0)
        out.append(path)
        if isinstance(value, dict):
            queue.extend((path + (k,), v) for k, v in value.items())
        elif isinstance(value, list):
            queue.extend((path + (i,), v) for i, v in enumerate(value))
    return out


def json_mutation(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    """Structural mutations of a certificate or a counterexample's JSON."""
    value = json.loads(data)
    kind = rng.choice(["wrong-type", "wrong-type", "delete-key", "unknown-key", "huge-int", "deep-nesting",
                       "shuffle-list", "duplicate-item", "swap-values", "huge-text", "float-literal", "not-object",
                       "odd-name"])
    paths = [p for p in json_paths(value) if p]
    if kind == "deep-nesting":
        depth = rng.choice([150, 5000, 200000])
        text = data.decode().rstrip()
        return (text[:-1] + ', "deep": ' + "[" * depth + "]" * depth + "}").encode(), kind
    if kind == "huge-int":
        path = rng.choice(paths)
        placeholder = "\x00HUGE\x00"
        set_at(value, path, placeholder)
        return json.dumps(value).replace(json.dumps(placeholder), rng.choice(["1" + "0" * 5000, "-" + "9" * 101,
                                                                              "1e400", "-1e-400"])).encode(), kind
    if kind == "float-literal":
        return re.sub(rb'": (\d+)([,\n])', lambda m: b'": ' + m.group(1) + b".0" + m.group(2), data, count=3), kind
    if kind == "not-object":
        return json.dumps(rng.choice([[], "text", 1, None, [value]])).encode(), kind
    if kind == "odd-name":
        strings = [p for p in paths if isinstance(get_at(value, p), str)]
        set_at(value, rng.choice(strings or paths), rng.choice(["x" * 300, "a/" * 40 + "b", "a\u0000b", ".", "/",
                                                                "/dev/zero", "../" * 30, "~", "\u00e9\u540d"]))
        return json.dumps(value).encode(), kind
    if kind == "huge-text":
        path = rng.choice(paths)
        set_at(value, path, "a" * rng.choice([10 ** 4, 10 ** 6]))
        return json.dumps(value).encode(), kind
    path = rng.choice(paths)
    parent = get_at(value, path[:-1])
    if kind == "delete-key" and isinstance(parent, (dict, list)):
        del parent[path[-1]]
    elif kind == "unknown-key":
        target = get_at(value, path) if isinstance(get_at(value, path), dict) else value
        target[rng.choice(["extra", "Format", "evidence ", "\u00e9"])] = rng.choice(JSON_VALUES)
    elif kind == "shuffle-list":
        lists = [p for p in paths if isinstance(get_at(value, p), list)]
        if lists:
            rng.shuffle(get_at(value, rng.choice(lists)))
    elif kind == "duplicate-item":
        lists = [p for p in paths if isinstance(get_at(value, p), list) and get_at(value, p)]
        if lists:
            items = get_at(value, rng.choice(lists))
            items.append(json.loads(json.dumps(rng.choice(items))))
    elif kind == "swap-values" and len(paths) >= 2:
        a, b = rng.sample(paths, 2)
        if a[:len(b)] != b and b[:len(a)] != a:
            va, vb = get_at(value, a), get_at(value, b)
            set_at(value, a, vb)
            set_at(value, b, va)
    else:
        kind = "wrong-type"
        set_at(value, path, json.loads(json.dumps(rng.choice(JSON_VALUES))))
    return json.dumps(value, indent=1).encode(), kind


def get_at(value, path):
    for key in path:
        value = value[key]
    return value


def set_at(value, path, new):
    get_at(value, path[:-1])[path[-1]] = new


# -- the cases -------------------------------------------------------------

def file_cases(rng: random.Random, cex: bytes) -> list:
    """One case made at random: (category, files, argv, user_file)."""
    roll = rng.random()
    name = rng.choice(SMALL) if rng.random() < 0.93 else rng.choice(LARGE)
    files = model_files(name)
    domain, plan, cert = f"models/{name}.circa", f"models/{name}.yaml", f"proofs/{name}.cert.json"
    plan_commands = [[plan, "--no-cert"], [plan, "--no-cert", "--engine", "zone"], [plan, "--no-cert", "--format", "json"],
                     ["taps", plan], ["export", plan, "--to", "tchecker", "-o", "out.tck"],
                     ["simulate", plan, "--runs", "3", "--horizon", "20s"], [plan, "--format", "sarif", "--no-cert"]]
    if roll < 0.25:
        data, kind = byte_mutation(rng, files[domain])
        files[domain] = data
        argv = rng.choice([["lint", domain], [plan, "--no-cert"], ["synth", domain, "-o", "out.yaml"]])
        return "domain bytes", kind, files, argv, domain
    if roll < 0.45:
        text, kind = domain_mutation(rng, files[domain].decode())
        files[domain] = text.encode()
        argv = rng.choice([["lint", domain], [plan, "--no-cert"], [plan, "--no-cert", "--engine", "zone"],
                           ["synth", domain, "-o", "out.yaml"]])
        return "domain tokens", kind, files, argv, domain
    if roll < 0.57:
        data, kind = byte_mutation(rng, files[plan])
        files[plan] = data
        return "plan bytes", kind, files, rng.choice(plan_commands + [["lint", plan]]), plan
    if roll < 0.75:
        text, kind = plan_mutation(rng, files[plan].decode())
        files[plan] = text.encode()
        return "plan tokens", kind, files, rng.choice(plan_commands + [["lint", plan]]), plan
    if roll < 0.87:
        if rng.random() < 0.4:
            data, kind = byte_mutation(rng, files[cert])
        else:
            data, kind = json_mutation(rng, files[cert])
        files[cert] = data
        return "certificate", kind, files, ["check", cert] + rng.choice([[], ["--format", "json"]]), None
    files = plan_files(CEX_PLAN)
    if rng.random() < 0.35:
        data, kind = byte_mutation(rng, cex)
    else:
        data, kind = json_mutation(rng, cex)
    files["cex.json"] = data
    argv = rng.choice([["check", "cex.json"], ["check", "cex.json", "--plan", f"models/{CEX_PLAN}.yaml"],
                       ["simulate", f"models/{CEX_PLAN}.yaml", "--replay", "cex.json"]])
    return "counterexample", kind, files, argv, None


def command_line_cases() -> list[tuple[str, list[str], dict[str, bytes]]]:
    """Odd command lines over an unmutated model (rover): every command with
    missing, extra, unknown and ill-valued options and odd paths."""
    plan, domain, cert = "models/rover.yaml", "models/rover.circa", "proofs/rover.cert.json"
    bad_values = {
        "--runs": ["-1", "0", "abc", "1e3", "10" * 30, ""],
        "--seed": ["-1", "x", "1" + "0" * 5000],
        "--horizon": ["abc", "-5s", "0", "1e30s", "1e5000", "nan", "inf", "5 parsecs", ""],
        "--max-memory": ["0", "-1", "abc", "1T", "1", "1K", "9" * 400, "1.5G", "G", ""],
        "--timeout": ["-5", "0", "abc", "1e5000", "nan", "inf", "0.000001", "1" + "0" * 400, ""],
        "--engine": ["zonee", "", "ZONE", "exact"],
        "--backend": ["cudd2", "", "pyeda"],
        "--format": ["xml", "", "JSON"],
        "--event-mean": ["-1", "0", "abc", "1e5000"],
        "--temporal-mean": ["-1", "abc"],
        "--bound-probability": ["2", "-1", "nan", "abc", "inf"],
        "--temporal-shape": ["normal"],
    }
    cases = []
    simulate = ["simulate", plan, "--runs", "2"]
    for option, values in bad_values.items():
        for value in values:
            if option in ("--runs", "--seed", "--horizon", "--event-mean", "--temporal-mean", "--bound-probability",
                          "--temporal-shape"):
                base = ["simulate", plan] + (["--runs", "2"] if option != "--runs" else [])
            elif option in ("--engine", "--format"):
                base = [plan, "--no-cert"]
            else:
                base = [plan, "--no-cert"]
            cases.append(("bad option values", base + [option, value], {}))
            if option in ("--max-memory", "--timeout"):
                for other in (["lint", domain], ["check", cert], ["synth", domain, "-o", "o.yaml"], simulate,
                              ["export", plan, "--to", "uppaal", "-o", "m.xml"], ["taps", plan]):
                    if value in ("0", "-5", "1", "1K", "0.000001"):
                        cases.append(("bad option values", other + [option, value], {}))
    every = {
        "verify": [[], [plan, "--cert"], [plan, "--cert", "c.json", "--no-cert"], [plan, plan, "--cert", "c.json"],
                   [plan, "--dot"], [plan, "--no-cert", "--frobnicate"], [plan, "extra-arg"], [plan, "--no-cert", "-x"],
                   [plan, "--no-cert", "--enigne", "zone"], [plan, "--no-cert", "--engine"], ["--no-cert", plan, "--quiet", "--quiet"],
                   [plan, "--no-cert", "--format", "json", "--format", "text"], [plan, plan, "--no-cert"],
                   [plan, "--no-cert", "--dot", "g.dot", "--timeline", "t.svg"], [plan, "--no-cert", "--svg", "g.svg"]],
        "lint": [[], ["--format", "sarif", domain], [domain, "--engine", "zone"], [domain, plan, cert], [domain, domain]],
        "check": [[], [cert, "--plan"], [cert, "--plan", "nope.yaml"], [cert, "--plan", plan], [cert, cert],
                  [plan], [domain], [cert, "--format", "junit"]],
        "synth": [[], [domain], [domain, "-o"], [plan, "-o", "o.yaml"], [domain, "-o", "o.yaml", "--engine", "zone"],
                  [domain, "-o", "o.yaml", "--no-abstraction"], [domain, domain, "-o", "o.yaml"]],
        "taps": [[], [domain], [plan, "-o"], [plan, "extra"], [cert]],
        "export": [[], [plan], [plan, "--to", "nusmv", "-o", "m"], [plan, "--to", "uppaal"], [plan, "-o", "m.xml"],
                   [plan, "--to", "uppaal", "-o", "m.q"], [plan, "--to", "uppaal", "-o", "m"],
                   [plan, "--to", "tchecker", "-o", "m.tck", "--force"]],
        "simulate": [[], [plan, "--runs"], [plan, "--replay", "nope.json"], [plan, "--replay", plan],
                     [plan, "--replay", cert], [plan, "--replay", domain], [plan, "--runs", "2", "--seed"],
                     [plan, "--runs", "1000000", "--horizon", "1000000s", "--timeout", "3"],
                     [plan, "--runs", "2", "--format", "sarif"]],
    }
    for command, variants in every.items():
        for rest in variants:
            cases.append(("command options", [command] + rest, {}))
    for word in (["verfy", plan], ["VERIFY", plan], ["--engine", "zone"], ["--", plan], ["-", "--no-cert"],
                 ["--version", "extra"], ["--help"], ["verify", "--help"], [""], [" "], ["--no-cert"]):
        cases.append(("command options", word, {}))
    paths = {
        "a directory": ".", "/dev/null": "/dev/null", "a missing folder": "nodir/x", "the root": "/",
        "an empty name": "", "a fifo-like device": "/dev/zero", "a name with NUL-free oddities": "é名 file",
        "a long name": "x" * 300, "a deep missing path": "a/" * 50 + "x",
    }
    for label, path in paths.items():
        for argv in ([path], ["lint", path], ["check", path], ["synth", path, "-o", "o.yaml"], ["taps", path],
                     ["simulate", path, "--runs", "1"], ["export", path, "--to", "tchecker", "-o", "m"],
                     [plan, "--cert", path], [plan, "--no-cert", "-o", path], [plan, "--no-cert", "--dot", path],
                     ["synth", domain, "-o", path], ["taps", plan, "-o", path],
                     ["export", plan, "--to", "uppaal", "-o", path], ["simulate", plan, "--runs", "1", "--replay", path],
                     ["check", cert, "--plan", path]):
            cases.append(("odd paths", argv, {}))
    for argv in ([plan, "-o", plan, "--no-cert"], [plan, "--cert", plan], [plan, "--cert", domain],
                 ["synth", domain, "-o", domain], ["synth", domain, "-o", domain, "--force"],
                 ["taps", plan, "-o", plan, "--force"], ["export", plan, "--to", "tchecker", "-o", plan, "--force"],
                 ["export", plan, "--to", "uppaal", "-o", "models/rover.xml", "--force"],
                 [plan, "--no-cert", "--dot", plan], [plan, "--cert", cert], ["check", cert, "--plan", cert],
                 [plan, "--no-cert", "-o", "out.txt", "--dot", "out.txt"]):
        cases.append(("input as output", argv, {}))
    return cases


def make_cases(seed: int, count: int, cex: bytes) -> list[Case]:
    rng = random.Random(seed)
    rover = model_files("rover")
    lines = command_line_cases()
    rng.shuffle(lines)
    n_lines = min(len(lines), count // 2)   # every odd command line when --count allows
    cases = [Case(category, argv, dict(rover, **files)) for category, argv, files in lines[:n_lines]]
    while len(cases) < count:
        category, kind, files, argv, user_file = file_cases(rng, cex)
        cases.append(Case(category, argv, files, user_file, kind))
    return cases


# -- running ---------------------------------------------------------------

def run_case(case: Case, index: int, python: list[str], env: dict[str, str], scratch: Path, timeout: float,
             keep: Path | None = None) -> Outcome:
    folder = scratch / f"case-{index:04d}"
    write_files(folder, case.files)
    (folder / "models").mkdir(exist_ok=True)
    (folder / "proofs").mkdir(exist_ok=True)

    def cap() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (HARNESS_MEMORY, HARNESS_MEMORY))
        resource.setrlimit(resource.RLIMIT_FSIZE, (256 << 20, 256 << 20))

    started = time.monotonic()
    try:
        done = subprocess.run(python + case.argv, cwd=folder, env=env, capture_output=True, timeout=timeout,
                              preexec_fn=cap, stdin=subprocess.DEVNULL)
        code, stderr = done.returncode, done.stderr.decode("utf-8", "replace")
    except subprocess.TimeoutExpired as expired:
        code, stderr = None, (expired.stderr or b"").decode("utf-8", "replace")
    seconds = time.monotonic() - started
    outcome = Outcome(case, code, seconds, stderr)
    if keep is not None and outcome.problems():
        shutil.copytree(folder, keep / folder.name, dirs_exist_ok=True)
        (keep / folder.name / "ARGV").write_text(json.dumps(case.argv) + "\n")
    shutil.rmtree(folder, ignore_errors=True)
    return outcome


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--count", type=int, default=400, help="number of cases (default: 400)")
    parser.add_argument("--timeout", type=float, default=60, help="seconds before a case counts as a hang")
    parser.add_argument("--jobs", type=int, default=2, help="cases run at once (default: 2)")
    parser.add_argument("--python", default=sys.executable, help="the interpreter to run circa_verify with")
    parser.add_argument("--show", type=int, default=3, help="stderr lines shown per failing case")
    parser.add_argument("--keep", type=Path, help="copy each failing case's folder here (outside the repository)")
    args = parser.parse_args(argv)
    python = [args.python, "-m", "circa_verify"]
    env = dict(os.environ, PYTHONPATH=str(ROOT), PYTHONDONTWRITEBYTECODE="1", COLUMNS="100")
    where = subprocess.run([args.python, "-c", "import circa_verify; print(circa_verify.__file__)"], env=env,
                           cwd=tempfile.gettempdir(), capture_output=True, text=True).stdout.strip()
    print(f"circa_verify imported from {where}")
    if not where.startswith(str(ROOT)):
        print(f"error: that is not this tree ({ROOT})", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory(prefix="circa-fuzz-") as name:
        scratch = Path(name)
        cex = counterexample(python, env, scratch)
        cases = make_cases(args.seed, args.count, cex)
        if args.keep is not None:
            args.keep.mkdir(parents=True, exist_ok=True)
        started = time.monotonic()
        with ThreadPoolExecutor(args.jobs) as pool:
            outcomes = list(pool.map(lambda pair: run_case(pair[1], pair[0], python, env, scratch, args.timeout,
                                                                  args.keep),
                                     enumerate(cases)))
        elapsed = time.monotonic() - started
    report(outcomes, args, elapsed)
    return 1 if any(o.problems() for o in outcomes) else 0


def report(outcomes: list[Outcome], args, elapsed: float) -> None:
    by_category: dict[str, list[Outcome]] = defaultdict(list)
    for outcome in outcomes:
        by_category[outcome.case.category].append(outcome)
    print(f"\n{len(outcomes)} cases, seed {args.seed}, {elapsed:.0f} s with {args.jobs} at once, "
          f"hang = over {args.timeout:g} s\n")
    header = f"| {'category':<18} | {'cases':>5} | {'exit codes seen':<34} | {'exit 3':>6} | {'traceback':>9} | " \
             f"{'hang':>4} | {'unlocated':>9} | {'slowest':>7} |"
    print(header)
    print("|" + "|".join("-" * (len(cell)) for cell in header.split("|")[1:-1]) + "|")
    for category in sorted(by_category):
        group = by_category[category]
        codes: dict[str, int] = defaultdict(int)
        for outcome in group:
            codes["hang" if outcome.code is None else str(outcome.code)] += 1
        seen = ", ".join(f"{code}: {n}" for code, n in sorted(codes.items()))

        def count(problem: str) -> int:
            return sum(problem in o.problems() for o in group)

        print(f"| {category:<18} | {len(group):>5} | {seen:<34} | {count('exit 3'):>6} | {count('traceback'):>9} | "
              f"{count('hang'):>4} | {count('unlocated'):>9} | {max(o.seconds for o in group):>6.1f}s |")
    accepted: dict[str, int] = defaultdict(int)
    for outcome in outcomes:
        if outcome.case.category in ("certificate", "counterexample") and outcome.code == 0:
            accepted[f"{outcome.case.category} {outcome.case.note}"] += 1
    if accepted:
        # not a failure by itself (a shuffled list, CRLF or a BOM says the same): look at the kinds
        print("\nmutated files `check` still calls valid: "
              + ", ".join(f"{kind} ({n})" for kind, n in sorted(accepted.items())))
    bad = [o for o in outcomes if o.problems()]
    print(f"\n{len(bad)} cases break the contract (exit 3, a traceback, a hang, an unlocated error in a user's file)")
    for outcome in bad:
        case = outcome.case
        print(f"\n- [{', '.join(outcome.problems())}] {case.category} ({case.note or 'command line'}): "
              f"circa-verify {' '.join(repr(a) if not a or ' ' in a else a[:80] for a in case.argv)}")
        for line in outcome.stderr.strip().splitlines()[-args.show:]:
            print(f"    {line[:160]}")


if __name__ == "__main__":
    sys.exit(main())
