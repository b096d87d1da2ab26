"""Regenerate docs/bad-inputs.md from the cases of test_bad_inputs.py:

    python -m tests.cli.bad_inputs_doc > docs/bad-inputs.md
"""

import pathlib
import re
import tempfile

from click.testing import CliRunner

from aerokit.cli import cli
from tests.cli.test_bad_inputs import CAR, CONFIG_CASES, RAW_CASES, REPAIRABLE, RUN_CASES, TRACK_CASES, run_case, wings

HEAD = """# Bad inputs and what aerokit answers

Every case below is a row of the table-driven test `tests/cli/test_bad_inputs.py`, run through
`aerokit check` as a user meets it (`aerokit run` gives the same message before any solve). All
exit with code 2 (usage or configuration error) and no traceback; a config problem names the
file, the key path and what is allowed, and all problems of a file are reported at once. Exit
codes of `aerokit run`: 0 converged, 2 bad input, 3 IPOPT did not converge (the result is still
written, marked `success = false`), 130 interrupted (no result file), 1 internal error (set
`AEROKIT_DEBUG=1` for the traceback). A track with a few bad rows is fixed only when asked
(`--repair`), and each change is listed (the table "With --repair"). Some inputs are met only
by solving (the table "Runs"): a car whose solution leaves its tyre's valid load range (exit 3,
the result written with `success = false`), a solver library that cannot be loaded (exit 2,
nothing written), an `ipopt.opt` in the working directory (ignored). Messages as printed
(temporary folders removed); regenerate with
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
    print("\n## Runs\n\n| input | exit code | what `aerokit run -q` says |\n|---|---|---|")
    for case, body, args, files, _, _ in RUN_CASES:
        res, _ = run_case(pathlib.Path(tempfile.mkdtemp()), body, args, files)
        lines = [line for line in res.output.splitlines() if line.startswith("error:")]
        if not lines:  # a run that went through: its status and iteration rows
            lines = [" ".join(line.split()) for line in res.output.splitlines() if line.startswith(("status", "iter"))]
        msg = re.sub(r"/tmp/[^ ]*?/(?=[\w.-]+\.(toml|csv|so))", "", " ".join(lines))
        print(f"| run: {case} | {res.exit_code} | `{msg.replace('|', '/')[:420]}` |")
    print("\n## With --repair\n\n| input | exit code | what the report says |\n|---|---|---|")
    for case, csv, _ in REPAIRABLE:
        r = CliRunner().invoke(cli, ["check", str(_track_config(csv)), "--repair"])
        notes = "; ".join(line for line in r.output.splitlines() if line.startswith("repaired"))
        print(f"| track: {case} | {r.exit_code} | `{notes}` |")


if __name__ == "__main__":
    main()
