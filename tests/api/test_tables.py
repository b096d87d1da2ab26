"""A Result as a pandas frame, an xarray dataset, a CSV or Parquet file, and its short repr."""

from __future__ import annotations

import sys

import numpy as np
import pytest
from click.testing import CliRunner

from aerokit.cli import cli
from aerokit.core.contract.errors import MissingPart
from aerokit.core.results.export import write_table
from aerokit.core.results.hdf5 import write_result


def test_repr_is_one_short_line_with_the_lap(quick_result):
    text = repr(quick_result)
    assert len(text) < 400 and "\n" not in text
    assert f"lap {quick_result.laptime:.3f} s" in text and "success" in text and "rear_wing.angle" in text
    assert len(repr(quick_result.track)) < 200 and len(repr(quick_result.trajectory["vx"])) < 200


def test_to_pandas_one_frame_over_distance_with_units(quick_result):
    df = quick_result.to_pandas()
    assert df.index.name == "s" and np.array_equal(df.index.to_numpy(), quick_result.s)
    assert list(df.columns) == ["t", *quick_result.trajectory]
    assert np.array_equal(df["vx"].to_numpy(), quick_result["vx"])
    assert np.array_equal(df["t"].to_numpy(), quick_result.t)
    units = df.attrs["units"]
    assert (units["s"], units["t"], units["vx"], units["delta"]) == ("m", "s", "m/s", "rad")
    assert all(units[k] == v.unit for k, v in quick_result.trajectory.items())
    assert df.attrs["long_names"]["vx"] == quick_result.trajectory["vx"].description
    assert df.attrs["laptime_s"] == quick_result.laptime
    wing = df.attrs["parameters"]["rear_wing.angle"]
    assert wing["unit"] == "deg" and wing["value"] == quick_result.parameter("rear_wing.angle").value
    assert df["vx"].attrs["units"]["vx"] == "m/s"  # a column carries the frame's attrs


def test_to_xarray_variables_over_s_and_the_parameters(quick_result):
    ds = quick_result.to_xarray()
    assert ds["vx"].dims == ("s",) and ds["vx"].attrs["units"] == "m/s"
    assert ds["s"].attrs["units"] == "m" and ds["t"].attrs["units"] == "s"
    assert np.array_equal(ds["vx"].values, quick_result["vx"])
    wing = ds["parameter_value"].sel(parameter="rear_wing.angle")
    assert float(wing) == quick_result.parameter("rear_wing.angle").value
    assert str(ds["parameter_unit"].sel(parameter="rear_wing.angle").values) == "deg"
    assert ds.attrs["laptime_s"] == quick_result.laptime and ds.attrs["success"] == 1


def test_csv_has_names_then_units_and_reads_back_exactly(quick_result, tmp_path):
    import pandas as pd

    path = write_table(quick_result, tmp_path / "q.csv", "csv")
    names, units = path.read_text(encoding="utf-8").splitlines()[:2]
    assert names.split(",")[:3] == ["s", "t", "vx"] and units.split(",")[:3] == ["m", "s", "m/s"]
    back = pd.read_csv(path, skiprows=[1])
    assert len(back) == len(quick_result.s)
    assert np.array_equal(back["vx"].to_numpy(), quick_result["vx"])  # shortest exact decimals
    with pytest.raises(Exception, match="already exists"):
        write_table(quick_result, path, "csv")


def test_parquet_keeps_units_per_field_and_the_attrs(quick_result, tmp_path):
    import pandas as pd
    import pyarrow.parquet as pq

    path = write_table(quick_result, tmp_path / "q.parquet", "parquet")
    field = pq.read_schema(path).field("vx")
    assert field.metadata[b"units"] == b"m/s"
    back = pd.read_parquet(path)
    assert np.array_equal(back["vx"].to_numpy(), quick_result["vx"])
    assert back.attrs["units"]["Fz_fl"] == "N" and back.attrs["laptime_s"] == quick_result.laptime


def test_export_command_writes_beside_the_result_and_refuses_to_overwrite(quick_result, tmp_path):
    h5 = tmp_path / "quick.h5"
    write_result(quick_result, h5)
    runner = CliRunner()
    res = runner.invoke(cli, ["export", str(h5)])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "quick.csv").is_file() and f"{len(quick_result.s)} rows" in res.output
    res = runner.invoke(cli, ["export", str(h5), "--format", "parquet", "-o", str(tmp_path / "x.parquet")])
    assert res.exit_code == 0 and (tmp_path / "x.parquet").is_file(), res.output
    res = runner.invoke(cli, ["export", str(h5)])
    assert res.exit_code == 2 and "already exists" in res.output


def test_without_pandas_the_message_names_the_extra(quick_result, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)  # import pandas now fails
    with pytest.raises(MissingPart, match=r"pip install 'aerokit\[export\]'"):
        quick_result.to_pandas()
    h5 = tmp_path / "quick.h5"
    write_result(quick_result, h5)
    res = CliRunner().invoke(cli, ["export", str(h5)])
    assert res.exit_code == 2 and "pip install 'aerokit[export]'" in res.output
    assert "Traceback" not in res.output and not (tmp_path / "quick.csv").exists()


def test_csv_header_rows_quote_a_name_or_unit_holding_a_comma(quick_result, tmp_path, monkeypatch):
    import csv

    import pandas as pd

    frame = pd.DataFrame({"s": [0.0, 1.0], 'torque, "rear"': [2.0, 3.0]}).set_index("s")
    frame.attrs["units"] = {"s": "m", 'torque, "rear"': "N,m"}
    monkeypatch.setattr(type(quick_result), "to_pandas", lambda self: frame)
    path = write_table(quick_result, tmp_path / "c.csv", "csv")
    rows = list(csv.reader(path.open(encoding="utf-8")))
    assert rows[0] == ["s", 'torque, "rear"'] and rows[1] == ["m", "N,m"]  # two columns, as many as the data
    assert rows[2] == ["0.0", "2.0"] and all(len(r) == 2 for r in rows)
