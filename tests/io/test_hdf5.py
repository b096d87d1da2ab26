"""Result files: round trip, documented layout, refusal of foreign, newer or damaged files."""

import h5py
import numpy as np
import pytest

import aerokit
from aerokit.core.contract.errors import ResultFileError
from aerokit.core.results.hdf5 import ENCODING_TYPE, write_result


def test_round_trip(tmp_path, quick_result):
    path = write_result(quick_result, tmp_path / "r.h5")
    back = aerokit.read_result(path)
    assert back.laptime == quick_result.laptime
    assert back.success and back.solver.return_status == "Solve_Succeeded"
    assert back.config_text == quick_result.config_text
    for name, ser in quick_result.trajectory.items():
        assert np.array_equal(back[name], ser.values), name
        assert back.trajectory[name].unit == ser.unit
    assert [p.name for p in back.parameters] == [p.name for p in quick_result.parameters]
    assert back.parameter("rear_wing.angle").value == quick_result.parameter("rear_wing.angle").value
    assert back.plugins == quick_result.plugins
    assert back.solver.stages == quick_result.solver.stages
    assert back.summary() == quick_result.summary()


def test_layout_has_units_scales_and_schema(tmp_path, quick_result):
    path = write_result(quick_result, tmp_path / "r.h5")
    with h5py.File(path, "r") as f:
        assert f.attrs["encoding-type"] == ENCODING_TYPE
        assert f.attrs["encoding-version"] == "1.4"
        assert "content-sha256" in f.attrs and "full-sha256" in f.attrs
        for group in ("states", "controls", "algebraics", "outputs"):
            for name, d in f["solution"][group].items():
                assert "units" in d.attrs and "long_name" in d.attrs, name
                assert d.dims[0][0].name == "/solution/s"
        for w in ("fl", "fr", "rl", "rr"):
            assert f["solution/outputs"][f"Fz_{w}"].attrs["units"] == "N"
        assert f["solution/states/vx"].attrs["units"] == "m/s"
        assert f["parameters/brake_balance"].attrs["optimised"]
        assert set(f["plugins/name"].asstr()[()]) >= {"static_wing", "pacejka96", "electric_4wd"}
        assert f["solver"].attrs["iterations"] == quick_result.solver.iterations
        # (1.3) what the powertrain declared, by component, in its unit, with the channel it summarises
        net = f["summaries/powertrain/energy_net"]
        assert net.attrs["units"] == "kWh" and net.attrs["channel"] == "battery_power" and net.attrs["take"] == "net"
        assert net[()] == pytest.approx(f["integrals/battery_power"][()] / 3.6e6, rel=1e-12)
        assert "energy" not in f  # the 1.2 group that knew one powertrain's channels


def test_reads_format_1_2_files_with_the_net_integrals_as_their_summaries(tmp_path, quick_result):
    """A 1.2 file has no /summaries: each integrated output's net integral stands in for them."""
    from aerokit.core.results.hdf5 import DATA_SUM, FULL_SUM, _checksum, _full_checksum

    path = write_result(quick_result, tmp_path / "old.h5")
    with h5py.File(path, "r+") as f:
        del f["summaries"]
        f.attrs["encoding-version"] = "1.2"
        f.attrs[DATA_SUM] = _checksum(f)
        f.attrs[FULL_SUM] = _full_checksum(f)
    back = aerokit.read_result(path)
    assert back.laptime == quick_result.laptime
    by_name = {s.name: s for s in back.summaries}
    assert set(by_name) == {f"{k}_integral" for k in quick_result.integrals}
    b = by_name["battery_power_integral"]
    assert b.value == quick_result.integrals["battery_power"]["net"] and b.unit == "J" and b.take == "net"


def test_never_silently_overwrites(tmp_path, quick_result):
    path = write_result(quick_result, tmp_path / "r.h5")
    with pytest.raises(ResultFileError, match="already exists"):
        write_result(quick_result, path)
    write_result(quick_result, path, overwrite=True)
    assert not list(tmp_path.glob(".*tmp"))


def test_refuses_newer_and_foreign_files(tmp_path, quick_result):
    path = write_result(quick_result, tmp_path / "r.h5")
    with h5py.File(path, "r+") as f:
        f.attrs["encoding-version"] = "2.0"
    with pytest.raises(ResultFileError, match="version 2.0 is not supported"):
        aerokit.read_result(path)
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f.create_dataset("x", data=[1, 2])
    with pytest.raises(ResultFileError, match="not an aerokit result"):
        aerokit.read_result(other)


def test_detects_modification_and_truncation(tmp_path, quick_result):
    path = write_result(quick_result, tmp_path / "r.h5")
    with h5py.File(path, "r+") as f:
        f["solution/states/vx"][0] = 1.0
    with pytest.raises(ResultFileError, match="checksum mismatch"):
        aerokit.read_result(path)
    good = write_result(quick_result, tmp_path / "g.h5")
    data = good.read_bytes()
    cut = tmp_path / "cut.h5"
    cut.write_bytes(data[: len(data) // 2])
    with pytest.raises(ResultFileError, match="truncated or corrupted|damaged|checksum"):
        aerokit.read_result(cut)
    with pytest.raises(ResultFileError, match="no such result file"):
        aerokit.read_result(tmp_path / "missing.h5")


def _drop(name):
    def f(h5):
        del h5[name]
    return f


def _set_attr(obj, key, value):
    def f(h5):
        h5[obj].attrs[key] = value
    return f


def _del_attr(obj, key):
    def f(h5):
        del h5[obj].attrs[key]
    return f


EDITS = [  # (what, edit of an open file): each must be reported as a checksum mismatch
    ("root lap time", _set_attr("/", "laptime_s", 42.0)),
    ("root success", _set_attr("/", "success", False)),
    ("solver success", _set_attr("solver", "success", False)),
    ("solver return status", _set_attr("solver", "return_status", "Solve_Succeeded!")),
    ("grid step", _set_attr("grid", "step", 1.0)),
    ("a stage's options", lambda h5: h5["solver/stages"][next(iter(h5["solver/stages"]))].attrs.modify(
        "options_json", "{}")),
    ("a unit", _set_attr("solution/states/vx", "units", "km/h")),
    ("a parameter bound", _set_attr("parameters/brake_balance", "upper", 2.0)),
    ("a check", _set_attr("checks", "dynamics_defect", 0.0)),
    ("an added attribute", _set_attr("track", "note", "edited")),
    ("a removed attribute", _del_attr("parameters/brake_balance", "optimised")),
    ("a removed group", _drop("warm_start")),
    ("a dimension-scale link", _del_attr("solution/states/vx", "DIMENSION_LIST")),
]


@pytest.mark.parametrize("what, edit", EDITS, ids=[e[0] for e in EDITS])
def test_checksum_covers_attributes_and_structure(tmp_path, quick_result, what, edit):
    path = write_result(quick_result, tmp_path / "r.h5")
    with h5py.File(path, "r+") as f:
        edit(f)
    with pytest.raises(ResultFileError, match="checksum mismatch"):
        aerokit.read_result(path)


def test_reads_format_1_0_files_unverified_and_refuses_1_1_without_the_full_checksum(tmp_path, quick_result):
    """A 1.0 file (before full-sha256) still reads, its datasets checked, marked unverified; a file
    labelled 1.0 that holds what a later format added is damaged; a 1.1 file must have both sums."""
    from tests.io.hostile_files import as_1_0, recompute

    path = write_result(quick_result, tmp_path / "old.h5")
    with h5py.File(path, "r+") as f:  # what 1.0 wrote: the groups and attributes 1.0 had, no full-sha256
        as_1_0(f)
        recompute(f)
    old = aerokit.read_result(path)
    assert old.laptime == quick_result.laptime and "no full checksum" in old.unverified
    with h5py.File(path, "r+") as f:
        f["solution/states/vx"][0] = 1.0
    with pytest.raises(ResultFileError, match="checksum mismatch"):
        aerokit.read_result(path)
    relabelled = write_result(quick_result, tmp_path / "relabelled.h5")
    with h5py.File(relabelled, "r+") as f:  # a current file relabelled 1.0: its attributes unchecked
        f.attrs["encoding-version"] = "1.0"
        del f.attrs["full-sha256"]
        f.attrs["laptime_s"] = 1.0
    with pytest.raises(ResultFileError, match="damaged result file: it says format 1.0 but holds"):
        aerokit.read_result(relabelled)
    new = write_result(quick_result, tmp_path / "new.h5")
    with h5py.File(new, "r+") as f:
        del f.attrs["full-sha256"]
    with pytest.raises(ResultFileError, match="full-sha256 missing"):
        aerokit.read_result(new)


def test_the_data_checksum_is_sha256_over_the_sorted_datasets(tmp_path, quick_result):
    """The data checksum, computed here from its definition (docs/results-format.md): SHA-256 over
    every dataset sorted by path, each its path and then its content's bytes. The writer computes it
    in the same pass as the full checksum; both are what the reader recomputes."""
    import hashlib

    import numpy as np

    from aerokit.core.results.hdf5 import DATA_SUM, FULL_SUM, _checksums

    path = write_result(quick_result, tmp_path / "sum.h5")
    with h5py.File(path, "r") as f:
        names = []
        f.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) else None)
        h = hashlib.sha256()
        for n in sorted(names):
            val = f[n][()]
            h.update(n.encode())
            if isinstance(val, bytes):
                h.update(val)
            elif np.asarray(val).dtype == object:
                for item in np.asarray(val).reshape(-1):
                    h.update(item if isinstance(item, bytes) else str(item).encode())
            else:
                h.update(np.ascontiguousarray(val).tobytes())
        assert f.attrs[DATA_SUM] == h.hexdigest()
        assert _checksums(f) == (f.attrs[DATA_SUM], f.attrs[FULL_SUM])
