"""Run one `aerokit run` in this process and report its peak memory (used by run_all.py)."""

import json
import resource
import sys

from aerokit.cli import cli

report = sys.argv[1]
try:
    cli.main(args=sys.argv[2:], standalone_mode=False)
    code = 0
except SystemExit as exc:  # click exits through SystemExit
    code = exc.code or 0
peak_kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
with open(report, "w") as f:
    json.dump({"exit_code": code, "peak_rss_mb": peak_kb / 1024.0}, f)
