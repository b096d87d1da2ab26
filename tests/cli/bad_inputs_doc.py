"""Regenerate docs/bad-inputs.md from the cases of test_bad_inputs.py:

    python -m tests.cli.bad_inputs_doc > docs/bad-inputs.md
"""

import pathlib
import re
import tempfile

from click.testing import CliRunner

from aerokit.cli import cli
from tests.cli.test_bad_inputs import (CAR, COMMAND_CASES, CONFIG_CASES, OUTPUT_CASES, PLUGIN_CASES, RAW_CASES,
                                      REPAIRABLE, RUN_CASES, TRACK_CASES, _circle_csv, check_with_plugins,
                                      help_with_plugins, hostile_result, output_case, run_case, wings)

HEAD = """# Bad inputs and what aerokit answers

Every case below is a row of the table-driven test `tests/cli/test_bad_inputs.py`, run through
`aerokit check` as a user meets it (`aerokit run` gives the same message before any solve). The
first table's cases all exit with code 2 (usage or configuration error) and no traceback; a
config problem names the file, the key path and what is allowed, and all problems of a file are
reported at once. Exit codes of `aerokit run`: 0 converged, 2 bad input (or an output that cannot
be written, found before the solve), 3 IPOPT did not converge or the solution is not physically
valid (the result is still written, marked `success = false`), 130 interrupted by Ctrl-C and 143
terminated by SIGTERM (the solve stops, no result file, nothing half-written), 1 internal error
(set `AEROKIT_DEBUG=1` for the traceback). A track with a few bad rows is fixed only when asked
(`--repair`), and each change is listed (the table "With --repair"). Some inputs are met only by
solving (the table "Runs"): a car whose solution leaves the load range its tyre model was fitted
on (exit 0 with a warning: the tyre's forces there are extrapolated), a solver library that cannot be loaded (exit 2, nothing
written), an `ipopt.opt` in the working directory (ignored). Output locations are checked by the
commands that solve and then write, before they solve (the table "Output locations"). Messages
as printed (temporary folders removed); regenerate with
`python -m tests.cli.bad_inputs_doc > docs/bad-inputs.md`.

Large track files are checked in seconds: `aerokit check` of a 1,000,000-point centre line (a
40 MB CSV, a 3.26 km stadium at 3 mm spacing) takes 2.0 s, median of 3 on a shared 2-core machine
at commit e19d67c (runs 1.7 to 2.4 s, 0.5 GB peak memory). The self-crossing test compares only
segments that share a cell of a uniform grid; before, it compared every pair (32 s at 20,000
points, growing with the square of the count), and a clean file is now parsed in one numpy call.
"""


PLUGINS_HEAD = """
## Plugins

A name that two distributions declare is never settled silently, built-ins included
(docs/plugins.md). Each row is a case of `test_plugin_names` or `test_plugin_commands`: fake
distributions (a `*.dist-info` with `entry_points.txt`, put on `sys.path`) with `aerokit check
configs/quickstart.toml`, or `aerokit run --help` in a fresh process.
"""

STRINGS_HEAD = """
## Strings from files

Config values, track file names and result-file strings are printed literally: rich markup is
escaped, and control characters and bidirectional overrides are shown as escapes (the resolved
config that `aerokit check` prints, and stores in the result file, is TOML that escapes them).
Cases of `test_check_prints_a_configs_strings_literally` and
`test_show_prints_a_result_files_strings_literally`.
"""


def _msg(args):
    r = CliRunner().invoke(cli, args)
    return r.exit_code, _clean(r.output)


def _clean(output, limit=420):
    out = re.sub(r"/tmp/[^ ]*?/(?=[\w.\[\]-]+\.(toml|csv|h5|py))", "", output.strip())
    out = out.replace(str(CAR.parent.parent.parent) + "/", "")
    return out.replace("\n", " ").replace("|", "/").replace("`", "'")[:limit]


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
    print(PLUGINS_HEAD)
    print("| installed, set or given | exit code | message |\n|---|---|---|")
    for case, dists, env, options, _, _ in PLUGIN_CASES:
        r = check_with_plugins(pathlib.Path(tempfile.mkdtemp()), dists, env, options)
        setting = " ".join([*(f"{k}={v}" for k, v in env.items()), *options])
        shown = r.output if r.exit_code else "\n".join(line for line in r.output.splitlines()
                                                       if line.startswith(("warning", "ok:")))
        print(f"| {case}{f' ({setting})' if setting else ''} | {r.exit_code} | `{_clean(shown, 700)}` |")
    for case, dists, _ in COMMAND_CASES:
        r = help_with_plugins(pathlib.Path(tempfile.mkdtemp()), dists)
        warning = " ".join(line for line in r.stderr.splitlines() if line)
        print(f"| {case} (`aerokit run --help`) | {r.returncode} | `{_clean(warning)}` |")
    print(STRINGS_HEAD)
    print("| input | exit code | printed as |\n|---|---|---|")
    d = pathlib.Path(tempfile.mkdtemp())
    (d / "[bold]oops.csv").write_text(_circle_csv(n=400))
    (d / "run.toml").write_text(f'extends = "{CAR.as_posix()}"\n[vehicle]\nname = "car\\u001b[31m\\u0000\\u0007\\r"\n'
                                '[track]\npath = "[bold]oops.csv"\n[grid]\nstep = 20.0\n' + wings())
    r = CliRunner().invoke(cli, ["check", str(d / "run.toml")], env={"COLUMNS": "200"})
    lines = [line for line in r.output.splitlines() if line.startswith(("name = \"car", "ok:"))]
    print(f"| config: vehicle.name with ESC, NUL, BEL and CR; track file [bold]oops.csv | {r.exit_code} | "
          f"`{_clean(' ... '.join(lines))}` |")
    from aerokit.core.results.hdf5 import write_result
    from aerokit.core.host.plugins import make_plugin_manager
    from aerokit.core.studies.run import run
    from tests.conftest import quickstart_config

    ps = make_plugin_manager()
    write_result(hostile_result(run(quickstart_config(d, ps, "quick", step=40.0), ps)), d / "hostile.h5")
    r = CliRunner().invoke(cli, ["show", str(d / "hostile.h5")], env={"COLUMNS": "200"})
    lines = [" ".join(line.split()) for line in r.output.splitlines() if line.startswith(("status", "track"))]
    print(f"| result: track name and status `[/oops] [bold]x` with ESC, BEL and U+202E | {r.exit_code} | "
          f"`{_clean(' ... '.join(lines))}` |")
    print("\n## Output locations, checked before the solve\n\n| case | exit code | message |\n|---|---|---|")
    for case, setup, _ in OUTPUT_CASES:
        d = pathlib.Path(tempfile.mkdtemp())
        code, out = output_case(d, setup)
        out = re.sub(r"(Usage:|Try ').*?\n", "", out.replace(str(d) + "/", "")).strip()
        print(f"| {case} | {code} | `{out.replace(chr(10), ' ').replace('|', '/')[:420]}` |")


if __name__ == "__main__":
    main()
