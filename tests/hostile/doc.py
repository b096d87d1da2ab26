"""Write the table of hostile and faulty inputs (every Case of tests/hostile) into docs/bad-inputs.md:

    python -m tests.hostile.doc
"""

from __future__ import annotations

import importlib
import pkgutil
import tempfile
from pathlib import Path

from tests.conftest import ROOT
from tests.hostile.harness import Case, invoke, message

START, END = "<!-- hostile inputs: start -->", "<!-- hostile inputs: end -->"
HEAD = """
## Hostile and faulty inputs

Cases of a security and reliability review (`tests/hostile`): files that are not what they say,
inputs that would read, write or run more than the docs allow, and inputs that used to hang or
end in an unhandled exception. Each runs as one aerokit command with a 10 s limit; none may
give a traceback or "internal error". Regenerate with `python -m tests.hostile.doc`.
"""


def cases() -> list[tuple[str, Case]]:
    import tests.hostile as pkg

    out = []
    for info in sorted(pkgutil.iter_modules(pkg.__path__), key=lambda m: m.name):
        if info.name.startswith("test_"):
            module = importlib.import_module(f"tests.hostile.{info.name}")
            area = (module.__doc__ or info.name).strip().splitlines()[0].rstrip(".")
            out += [(area, c) for c in getattr(module, "CASES", [])]
    return out


def table() -> str:
    rows, area_now = [], None
    for area, case in cases():
        if area != area_now:
            rows += ["", f"### {area}", "", "| case | exit | message |", "|---|---|---|"]
            area_now = area
        with tempfile.TemporaryDirectory() as d:
            folder = Path(d)
            res = invoke(case.make(folder), folder, case.seconds, case.env)
            text = message(res, folder).replace("|", "\\|")
            if len(text) > 400:
                text = text[:400] + " ..."
            rows.append(f"| {case.id} | {res.exit_code} | `{text}` |")
    return "\n".join([START, HEAD.rstrip(), *rows, END]) + "\n"


def main() -> None:
    doc = ROOT / "docs" / "bad-inputs.md"
    text = doc.read_text(encoding="utf-8")
    if START in text:
        before, rest = text.split(START, 1)
        after = rest.split(END, 1)[1].lstrip("\n")
        text = before + table() + after
    else:
        text = text.rstrip("\n") + "\n\n" + table()
    doc.write_text(text, encoding="utf-8")


if __name__ == "__main__":
    main()
