"""Regenerate docs/bad-inputs.md from the cases of test_bad_inputs.py:

    python -m tests.cli.bad_inputs_doc > docs/bad-inputs.md
"""

import pathlib
import re
import tempfile

from click.testing import CliRunner

from aerokit.cli import cli
from tests.cli.test_bad_inputs import (CAR, CONFIG_CASES, OUTPUT_CASES, RAW_CASES, REPAIRABLE, TRACK_CASES,
                                       output_case, wings)

HEAD = """# Bad inputs and what aerokit answers

Every case below is a row of the table-driven test `tests/cli/test_bad_inputs.py`, run through
`aerokit check` as a user meets it (`aerokit run` gives the same message before any solve). All
exit with code 2 (usage or configuration error) and no traceback; a config problem names the
file, the key path and what is allowed, and all problems of a file are reported at once. Exit
codes of `aerokit run`: 0 converged, 2 bad input (or an output that cannot be written, found
before the solve), 3 IPOPT did not converge (the result is still written, marked
`success = false`), 130 interrupted by Ctrl-C and 143 terminated by SIGTERM (the solve stops, no
result file, nothing half-written), 1 internal error (set `AEROKIT_DEBUG=1` for the traceback).
A track with a few bad rows is fixed only when asked (`--repair`), and each change is listed.
Output locations are checked by the commands that solve and then write, before they solve
(last table). Messages as printed (temporary folders removed); regenerate with
`python -m tests.cli.bad_inputs_doc > docs/bad-inputs.md`.
"""


def _msg(args):
    r = CliRunner().invoke(cli, args)
    out = re.sub(r"/tmp/[^ ]*?/(?=[\w.-]+\.(toml|csv))", "", r.output.strip())
    out = out.replace(str(CAR.parent.parent.parent) + "/", "")
    return r.exit_code, out.replace("\n", " ").replace("|", "/")[:420]


def _track_config(csv):
    d = pathlib.Path(tempfile.mkdtemp())
    (d / "track.csv").write_text(csv)
    p = d / "run.toml"
    p.write_text(f'extends = "{CAR.as_posix()}"\n[track]\npath = "track.csv"\n[grid]\nstep = 5.0\n' + wings())
    return p


def main():
    print(HEAD)
    print("| input | exit code | message |\n|---|---|---|")
    for case, body, _ in CONFIG_CASES:
        p = pathlib.Path(tempfile.mkdtemp()) / "bad.toml"
        p.write_text(f'extends = "{CAR.as_posix()}"\n' + body)
        print("| config: {} | {} | `{}` |".format(case, *_msg(["check", str(p)])))
    for case, text, _ in RAW_CASES:
        p = pathlib.Path(tempfile.mkdtemp()) / "bad.toml"
        p.write_text(text)
        print("| file: {} | {} | `{}` |".format(case, *_msg(["check", str(p)])))
    for case, csv, _ in TRACK_CASES:
        print("| track: {} | {} | `{}` |".format(case, *_msg(["check", str(_track_config(csv))])))
    print("\n## With --repair\n\n| input | exit code | what the report says |\n|---|---|---|")
    for case, csv, _ in REPAIRABLE:
        r = CliRunner().invoke(cli, ["check", str(_track_config(csv)), "--repair"])
        notes = "; ".join(line for line in r.output.splitlines() if line.startswith("repaired"))
        print(f"| track: {case} | {r.exit_code} | `{notes}` |")
    print("\n## Output locations, checked before the solve\n\n| case | exit code | message |\n|---|---|---|")
    for case, setup, _ in OUTPUT_CASES:
        d = pathlib.Path(tempfile.mkdtemp())
        code, out = output_case(d, setup)
        out = re.sub(r"(Usage:|Try ').*?\n", "", out.replace(str(d) + "/", "")).strip()
        print(f"| {case} | {code} | `{out.replace(chr(10), ' ').replace('|', '/')[:420]}` |")


if __name__ == "__main__":
    main()
