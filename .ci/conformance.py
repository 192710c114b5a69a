"""Run every case of ../shared/spec/conformance through the circa-verify command.

Each plan runs with every engine (the latency engine on every BDD backend;
``exact``, whose verdict must be the zone verdict of expected.json)
and its exit status must match the verdict of expected.json (0 verified, 1 violation); each bad input must exit 2 and
name the expected ``file:line`` on standard error. A case whose engine is not
available (exit 3 saying so) is listed by name as pending, never skipped in
silence. Exit status: 0 when every case matches (pending ones listed), 1 when
any case disagrees.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

EXIT_OF = {"verified": 0, "violation": 1}


def run(command: list[str], cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(command, cwd=cwd, capture_output=True, text=True, timeout=600)


def main() -> int:
    cases = Path(sys.argv[1]).resolve()
    tool = sys.argv[2]
    expected = json.loads((cases / "expected.json").read_text())
    failures: list[str] = []
    pending: list[str] = []
    passed = 0
    for name, want in sorted(expected.items()):
        if "error" in want:
            runs = [("lint", [tool, "lint", name] if name.endswith(".circa") else [tool, name])]
        else:
            runs = [(engine, [tool, name, "--engine", engine]) for engine in ("latency", "zone", "exact")]
            # the latency engine's verdict must not depend on the BDD package
            runs += [(f"latency/{backend}", [tool, name, "--engine", "latency", "--backend", backend])
                     for backend in ("cudd", "autoref", "pyeda")]
        for label, command in runs:
            result = run(command, cases)
            case = f"{name} [{label}]"
            if result.returncode == 3 and "not available" in result.stderr:
                pending.append(case)
                print(f"PENDING {case}: {result.stderr.strip()}")
                continue
            if "error" in want:
                location = want["error"]
                ok = result.returncode == 2 and location + ":" in result.stderr and "Traceback" not in result.stderr
                detail = f"exit {result.returncode}, wanted 2 naming {location}"
            else:
                # engine exact answers the zone verdict (INTERFACE.md section 3)
                answers = {"exact": "zone"}.get(label, label.split("/")[0])
                wanted = EXIT_OF[want[answers]]
                ok = result.returncode == wanted
                detail = f"exit {result.returncode}, wanted {wanted} ({want[answers]}: {want['why']})"
            if ok:
                passed += 1
                print(f"ok      {case}")
            else:
                failures.append(case)
                print(f"FAIL    {case}: {detail}")
                print("        stdout: " + result.stdout.strip().replace("\n", "\n                "))
                print("        stderr: " + result.stderr.strip().replace("\n", "\n                "))
    print(f"conformance: {passed} passed, {len(failures)} failed, {len(pending)} pending")
    if pending:
        print("pending (engine not available yet): " + ", ".join(pending))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
