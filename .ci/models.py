"""Every plan in models/ has the verdict it promises, and proofs/ is fresh.

A plan promises a violation with a comment line ``# expect: violation``
(and ``# expect: zone verified`` where only the latency bounds fail it);
every other plan must verify with both engines. Every plan that verifies
with its own engine must name a certificate in proofs/. Every certificate in proofs/ must pass ``circa-verify check``
(a model change that breaks a proof, or a stale proof, fails here).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import yaml


def main() -> int:
    tool = sys.argv[1]
    root = Path(__file__).resolve().parent.parent
    failures = []
    certified = set()
    plans = sorted((root / "models").glob("**/*.yaml"))
    if not plans:
        print("FAIL no plans in models/")
        return 1
    for plan in plans:
        text = plan.read_text()
        data = yaml.safe_load(text) or {}
        wants_violation = any(line.strip() == "# expect: violation" for line in text.splitlines())
        want = 1 if wants_violation else 0
        for engine in ("latency", "zone"):
            if wants_violation and engine == "zone" and "# expect: zone verified" in text:
                wanted = 0
            else:
                wanted = want
            result = subprocess.run([tool, str(plan), "--engine", engine, "--quiet", "--no-cert"], capture_output=True, text=True,
                                    cwd=root, timeout=900)
            status = "ok  " if result.returncode == wanted else "FAIL"
            print(f"{status} {plan.relative_to(root)} [{engine}]: exit {result.returncode}, wanted {wanted}")
            if result.returncode != wanted:
                failures.append(f"{plan.name} [{engine}]")
                print(result.stdout[-3000:], result.stderr[-3000:])
        zone_verified = wants_violation and "# expect: zone verified" in text
        if not wants_violation or zone_verified:
            cert = data.get("certificate")
            if not cert:
                failures.append(f"{plan.name}: a verified plan names no certificate in proofs/")
                print(f"FAIL {plan.relative_to(root)}: no certificate named")
            else:
                certified.add((plan.parent / cert).resolve())
    certs = sorted((root / "proofs").glob("*.cert.json"))
    for cert in certs:
        result = subprocess.run([tool, "check", str(cert)], capture_output=True, text=True, cwd=root, timeout=900)
        status = "ok  " if result.returncode == 0 else "FAIL"
        print(f"{status} check {cert.relative_to(root)}: {result.stdout.strip() or result.stderr.strip()}")
        if result.returncode != 0:
            failures.append(f"check {cert.name}")
    missing = certified - {c.resolve() for c in certs}
    for cert in sorted(missing):
        failures.append(f"missing certificate {cert}")
        print(f"FAIL missing certificate {cert}")
    print(f"models: {len(failures)} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
