"""Result files as untrusted input: flipped bits, truncations and crafted files with recomputed
checksums either read as the original or are refused as "damaged result file", never another
exception (docs/results-format.md, "Reading rules")."""

from __future__ import annotations

import hashlib
import io
import json
import random
import time
from collections import Counter
from pathlib import Path

import h5py
import numpy as np
import pytest

from aerokit.core.contract.errors import ResultFileError
from aerokit.core.results.hdf5 import read_result
from aerokit.core.results.hdf5_guard import Damaged, Limits, parse_json
from tests.io import hostile_files as H


def fingerprint(r) -> str:
    """Everything a reader gets from a result, as one digest (NaN equal to NaN)."""
    h = hashlib.sha256(json.dumps(r.summary(), sort_keys=True, default=str).encode())
    h.update(r.config_text.encode() + repr((r.plugins, r.components, r.grid, r.checks, r.solver.stages)).encode())
    arrays = [r.s, r.t, *(v.values for v in r.trajectory.values()), *r.mesh.values(), *r.warm_start.values(),
              r.track.s, r.track.x, r.track.kappa, *r.solver.history.values()]
    for a in arrays:
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


def outcome(path: Path, expected: str) -> str:
    try:
        r = read_result(path)
    except ResultFileError as exc:
        text = str(exc)
        if not text.startswith(str(path)):
            return f"message without the file: {text[:80]}"
        if "damaged result file" in text:
            return "damaged"
        return "newer format" if "upgrade aerokit" in text else f"other refusal: {text[:80]}"
    except Exception as exc:  # what must never happen
        return f"crash: {type(exc).__name__}: {str(exc)[:80]}"
    return "identical" if fingerprint(r) == expected else "read differently (undetected change)"


CLEAN = {"identical", "damaged", "newer format"}


def fuzz(folder: Path, flips: int, cuts: int, seed: int = 28) -> tuple[Counter, float]:
    """``flips`` files each with one bit flipped and ``cuts`` truncated ones, each from a fresh copy."""
    src = H.base_result()
    data = src.read_bytes()
    expected = fingerprint(read_result(src))
    rng = random.Random(seed)
    counts: Counter = Counter()
    t0 = time.perf_counter()
    for i in range(flips + cuts):
        b = bytearray(data)
        if i < flips:
            bit = rng.randrange(len(b) * 8)
            b[bit // 8] ^= 1 << (bit % 8)
        else:
            del b[rng.randrange(len(b)):]
        path = folder / f"fuzz{i}.h5"
        path.write_bytes(bytes(b))
        counts[outcome(path, expected)] += 1
        path.unlink()
    return counts, time.perf_counter() - t0


def _report(counts: Counter, seconds: float) -> str:
    n = sum(counts.values())
    clean = sum(v for k, v in counts.items() if k in CLEAN)
    return f"{n} files, {100 * clean / n:.1f} % clean in {seconds:.1f} s: {dict(counts)}"


def test_flipped_bits_and_truncations_read_as_before_or_are_damaged(tmp_path):
    counts, seconds = fuzz(tmp_path, flips=200, cuts=30)
    print(_report(counts, seconds))
    assert set(counts) <= CLEAN, _report(counts, seconds)
    assert counts["damaged"] > 0


@pytest.mark.slow
def test_many_flipped_bits(tmp_path):
    counts, seconds = fuzz(tmp_path, flips=1000, cuts=100, seed=2028)
    print(_report(counts, seconds))
    assert set(counts) <= CLEAN, _report(counts, seconds)


CRAFTED = [  # (edit, what the message says): every file has both checksums recomputed
    (H.external_link, "an external link /solution/states/vx to other.h5; result files hold no links"),
    (H.soft_link, "a soft link /solution/states/vx to /solution/states/vy"),
    (H.virtual_dataset, "/solution/states/vx is a virtual dataset"),
    (H.external_storage, "/solution/states/vx keeps its data in the external file"),
    (H.second_name, "is a second name of"),
    (H.huge_declared, "/solution/outputs/huge declares 80,000,000,000 bytes but holds 0 bytes"),
    (H.gzip_bomb, "/solution/outputs/bomb declares 33,554,432 bytes from"),
    (H.deep_json, "attribute options_json of /solver/stages/00_solve is JSON nested"),
    (H.ragged_rounds, "the columns of /refinement/rounds have different lengths (laptime_s 3, round 2)"),
    (H.ragged_series, "/solution/states/vy has"),
    (H.no_states, "/solution/states missing"),
    (H.text_series, "/solution/states/vx is text of shape"),
    (H.text_check, "attribute dynamics_defect of /checks is str 'tiny', not a number"),
    (H.relabelled_1_0, "it says format 1.0 but holds integrals, invalid_reason, physically_valid"),
]


@pytest.mark.parametrize("edit, message", CRAFTED, ids=[c[0].__name__ for c in CRAFTED])
def test_crafted_files_with_recomputed_checksums_are_damaged(tmp_path, edit, message):
    path = H.crafted(tmp_path, edit)
    t0 = time.perf_counter()
    with pytest.raises(ResultFileError) as exc:
        read_result(path)
    assert time.perf_counter() - t0 < 5
    assert str(exc.value).startswith(f"{path}: damaged result file: ") and message in str(exc.value), exc.value
    assert "999" not in str(exc.value)  # nothing of the other file


def test_a_format_1_0_file_reads_unverified(tmp_path):
    """A file as 1.0 wrote it reads, datasets checked, marked unverified; any later addition makes it damaged."""
    path = H.crafted(tmp_path, H.as_1_0)
    r = read_result(path)
    assert r.unverified.startswith("format 1.0 files carry no full checksum") and r.source == str(path)
    assert r.summary()["verified"] is False and "cannot be trusted" in r.summary()["unverified"]
    later = H.crafted(tmp_path, lambda f, d: f["grid"].attrs.__setitem__("mesh", "uniform"), "later.h5", path)
    with pytest.raises(ResultFileError, match="says format 1.0 but holds /grid mesh"):
        read_result(later)
    with h5py.File(path, "r+") as f:
        f["solution/states/vx"][0] = 1.0  # its datasets are still checked
    with pytest.raises(ResultFileError, match="checksum mismatch"):
        read_result(path)


def test_foreign_files_are_not_called_damaged(tmp_path):
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f["x"] = h5py.SoftLink("/nowhere")
    with pytest.raises(ResultFileError, match="not an aerokit result"):
        read_result(other)
    (tmp_path / "text.h5").write_text("not hdf5")
    with pytest.raises(ResultFileError, match="damaged result file: not a readable HDF5 file"):
        read_result(tmp_path / "text.h5")


def test_json_is_parsed_with_a_depth_bound():
    assert parse_json('{"a": "[[[[", "b": [1, [2]]}', "x") == {"a": "[[[[", "b": [1, [2]]}
    for text in ("[" * 33 + "]" * 33, "[" * 200_000 + "]" * 200_000, '{"a":' * 40 + "1" + "}" * 40):
        with pytest.raises(Damaged, match="nested"):
            parse_json(text, "x")
    with pytest.raises(Damaged, match="characters of JSON"):
        parse_json("[" + "1," * 100 + "1]", "x", Limits(max_text=100))


def _mutations(f: h5py.File, rng: random.Random, n: int):
    """``n`` (what, edit) pairs, each a wrong value for one attribute or dataset of the layout."""
    attrs_, sets = [], []
    f.visititems(lambda name, o: sets.append(name) if isinstance(o, h5py.Dataset) else None)
    for name in ["", *sets, *[k for k in f if isinstance(f[k], h5py.Group)]]:
        obj = f[name] if name else f
        attrs_ += [(name, k) for k in obj.attrs if k not in ("content-sha256", "full-sha256", "encoding-type",
                                                            "encoding-version", "DIMENSION_LIST", "REFERENCE_LIST",
                                                            "CLASS", "NAME")]
    values = ["text", 1e300, -1, np.arange(3.0), True, float("nan")]
    out = []
    for _ in range(n):
        if rng.random() < 0.6:
            name, key = rng.choice(attrs_)
            value = rng.choice(values)
            out.append((f"/{name} {key} = {value!r}", lambda f, d, n=name, k=key, v=value: (f[n] if n else f)
                        .attrs.__setitem__(k, v)))
        else:
            name = rng.choice(sets)
            value = rng.choice([np.zeros((2, 2)), np.array(["a", "b"], dtype=object), np.float64(1.5), np.zeros(1)])
            out.append((f"/{name} = {value!r:.30}", lambda f, d, n=name, v=value: _swap(f, n, v)))
    return out


def _swap(f: h5py.File, name: str, value) -> None:
    d = f[name]
    for scale in list(d.dims[0].values()) if d.ndim else []:
        d.dims[0].detach_scale(scale)
    if d.attrs.get("CLASS") == b"DIMENSION_SCALE":
        return  # a scale keeps its attached datasets' references: left alone
    del d
    del f[name]
    f.create_dataset(name, data=value, dtype=h5py.string_dtype() if value.dtype == object else None)


def semantic_fuzz(folder: Path, n: int, seed: int) -> Counter:
    """Wrong values where the layout wants others, checksums recomputed: each reads and shows
    (``aerokit show``'s summary, text and JSON) or is damaged."""
    from rich.console import Console

    from aerokit.presentation.console import summary

    with h5py.File(H.base_result(), "r") as f:
        cases = _mutations(f, random.Random(seed), n)
    counts: Counter = Counter()
    for i, (what, edit) in enumerate(cases):
        path = H.crafted(folder, edit, f"m{i}.h5")
        try:
            r = read_result(path)
            Console(file=io.StringIO(), width=120).print(summary(r, title="x"))
            json.dumps(r.summary())
            counts["shown"] += 1
        except ResultFileError as exc:
            counts["damaged" if "damaged result file: " in str(exc) else f"other: {exc}"] += 1
        except Exception as exc:
            counts[f"crash: {what}: {type(exc).__name__}: {exc}"] += 1
        path.unlink()
    return counts


def test_wrong_values_with_recomputed_checksums_are_shown_or_damaged(tmp_path):
    counts = semantic_fuzz(tmp_path, 25, seed=5)
    print(dict(counts))
    assert set(counts) <= {"shown", "damaged"}, counts


@pytest.mark.slow
def test_many_wrong_values(tmp_path):
    counts = semantic_fuzz(tmp_path, 300, seed=6)
    print(dict(counts))
    assert set(counts) <= {"shown", "damaged"}, counts
