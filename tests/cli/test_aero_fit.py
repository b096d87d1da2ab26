"""aerokit aero fit recovers known polynomials from samples and reports the residuals."""

import json

import numpy as np
from click.testing import CliRunner

from aerokit.cli import cli


def test_fit_recovers_table_4_rear_wing_drag(tmp_path):
    angle = np.linspace(0, 30, 11)
    cd = 2.90e-3 * angle + 7.87e-5 * angle ** 2
    cl = -2.18e-2 * angle + 1.11e-3 * angle ** 2 + 1.56e-5 * angle ** 3 - 2.75e-6 * angle ** 4 + 4.92e-8 * angle ** 5
    path = tmp_path / "rw.csv"
    path.write_text("angle,CD,CL_rear\n" + "\n".join(f"{a},{d},{c}" for a, d, c in zip(angle, cd, cl)))
    res = CliRunner().invoke(cli, ["aero", "fit", str(path), "--order", "5", "--json"])
    assert res.exit_code == 0, res.output
    fits = {f["component"]: f for f in json.loads(res.output)["fits"]}
    assert np.allclose(fits["CD"]["coefficients"][:2], [2.90e-3, 7.87e-5], rtol=1e-6)
    assert np.allclose(fits["CL_rear"]["coefficients"], [-2.18e-2, 1.11e-3, 1.56e-5, -2.75e-6, 4.92e-8], rtol=1e-5)
    assert fits["CD"]["rms"] < 1e-12
    out = tmp_path / "el.toml"
    res = CliRunner().invoke(cli, ["aero", "fit", str(path), "--order", "2", "--element", "RW2", "-o", str(out)])
    assert res.exit_code == 0
    import tomllib

    el = tomllib.loads(out.read_text())["elements"]["RW2"]
    assert el["range"] == [0.0, 30.0] and len(el["CD"]) == 2


def test_fit_reports_bad_samples(tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("alpha,CD\n0,0\n")
    res = CliRunner().invoke(cli, ["aero", "fit", str(path)])
    assert res.exit_code == 2 and "first column must be 'angle'" in res.output
