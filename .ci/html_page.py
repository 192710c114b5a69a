"""The HTML page of every conformance case, rendered in headless Chromium.

Issue 14, item 4: ``circa-verify CASES... --html PAGE`` under each engine
makes one page of the whole run; Chromium (the distribution's package,
through ``tests/headless.py``, the same driver the tests use) opens it, and
what a person reads on it must hold every case: its path, the verdict of
expected.json in words (bad input with its ``file:line``), and the "Why" of
each violation. The page and its screenshot are kept in ``ARTIFACTS`` (an
argument) for a person to look at. Exit 0 when every case is on the page.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

from headless import decode_png, render  # noqa: E402  (tests/headless.py)

WORDS = {"verified": "\u2713 VERIFIED", "violation": "\u2717 VIOLATION"}


def main() -> int:
    cases = Path(sys.argv[1]).resolve()
    tool = sys.argv[2]
    artifacts = Path(sys.argv[3]).resolve()
    artifacts.mkdir(parents=True, exist_ok=True)
    expected = json.loads((cases / "expected.json").read_text())
    plans = sorted(name for name in expected if name.endswith(".yaml"))
    failures: list[str] = []
    for engine in ("latency", "zone"):
        page = artifacts / f"conformance-{engine}.html"
        result = subprocess.run([tool, *plans, "--engine", engine, "--no-cert", "--html", str(page)], cwd=cases,
                                capture_output=True, text=True, timeout=900)
        bad = any("error" in expected[name] for name in plans)
        if result.returncode != (2 if bad else 1) or not page.exists():
            failures.append(f"{engine}: exit {result.returncode}, page written: {page.exists()}\n{result.stderr}")
            continue
        shown = render(page, width=1200, height=900)
        (artifacts / f"conformance-{engine}.png").write_bytes(shown.png)
        width, height, _bpp, _rows = decode_png(shown.png)
        if (width, height) != (1200, 900):
            failures.append(f"{engine}: a screenshot of {width}x{height}")
        text = shown.text
        for number, name in enumerate(plans, 1):
            want = expected[name]
            heading = f"{number}. {name}"
            if heading not in text:
                failures.append(f"{engine}: {name}: no section headed {heading!r}")
            if "error" in want:
                if "BAD INPUT" not in text or want["error"] + ":" not in text:
                    failures.append(f"{engine}: {name}: the bad input at {want['error']} is not on the page")
                continue
            section = text[text.find(heading):]
            if not section.splitlines()[0].rstrip().endswith(WORDS[want[engine]]):
                failures.append(f"{engine}: {name}: the page does not say {WORDS[want[engine]]!r} "
                                f"in its heading: {section.splitlines()[0]!r}")
            if want[engine] == "violation" and "Why:" not in section.split(f"{number + 1}. ")[0]:
                failures.append(f"{engine}: {name}: no Why line on the page")
        print(f"{engine}: {len(plans)} cases on the page {page} ({len(text.splitlines())} lines read), screenshot "
              f"{page.with_suffix('.png')}")
    for failure in failures:
        print("FAIL", failure)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
