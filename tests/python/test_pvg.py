"""`import pvg` against the C++ it is built from (docs/python.md).

Run by ctest (`python.pytest`) with PYTHONPATH at the build's python/ folder and
PVG_CLI / PVG_REFERENCE naming the `pvg` tool and tests/python/reference.cpp's program.
"""
import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import pvg

CLI = os.environ.get("PVG_CLI", "pvg")
REFERENCE = os.environ.get("PVG_REFERENCE", "pvg_python_reference")
DEMOS = Path(pvg.data_dir) / "demos"
URDF = Path(pvg.data_dir) / "robots" / "panda_like.urdf"


@pytest.fixture(scope="module")
def trained():
    return pvg.train(str(DEMOS), threads=2)


@pytest.fixture(scope="module")
def guides_file(trained, tmp_path_factory):
    path = tmp_path_factory.mktemp("guides") / "guides.json"
    trained.save(str(path))
    return path


def test_version():
    # "pvg 0.1.0, flash image format versions 2 (unsigned) and 3 (signed)"
    cli = subprocess.run([CLI, "--version"], capture_output=True, text=True, check=True).stdout
    assert pvg.__version__ == cli.split()[1].rstrip(",")


def test_json_round_trip_is_byte_identical(guides_file):
    text = guides_file.read_text()
    assert pvg.GuideSet.load(str(guides_file)).to_json() == text
    assert pvg.GuideSet.from_json(text).to_json() == text


def test_train_matches_the_cli(trained, tmp_path):
    out = tmp_path / "cli.json"
    subprocess.run([CLI, "train", str(DEMOS), "-o", str(out), "--no-progress"], check=True, stdout=subprocess.DEVNULL)
    assert trained.to_json() == out.read_text()
    report = trained.report
    assert [g["name"] for g in report["guides"]] == trained.names
    assert report["guides"][0]["gaussians"] == trained.gaussians[0]


def test_train_from_numpy_equals_train_from_csv(trained):
    files = sorted(DEMOS.glob("*.csv"))
    arrays = [np.loadtxt(f, delimiter=",", skiprows=1) for f in files]
    from_numpy = pvg.train(arrays, names=[f.stem for f in files], threads=2)
    assert from_numpy.to_json() == trained.to_json()


def _reference(guides_file):
    lines = subprocess.run([REFERENCE, str(guides_file), str(URDF)], capture_output=True, text=True,
                           check=True).stdout.splitlines()
    return [line.split() for line in lines]


def _hex(values):
    return np.array([float.fromhex(v) for v in values])


def test_evaluate_is_the_core_to_the_last_bit(trained, guides_file):
    rows = [r for r in _reference(guides_file) if r[0] == "eval"]
    assert len(rows) == 41 * len(trained)
    for guide in range(len(trained)):
        mine = [r for r in rows if int(r[1]) == guide]
        s = _hex([r[2] for r in mine])
        mean, jacobian, covariance = trained.evaluate(s, guide=guide)
        want = np.array([_hex(r[3:]) for r in mine])
        assert np.array_equal(mean, want[:, 0:3])
        assert np.array_equal(jacobian, want[:, 3:6])
        assert np.array_equal(covariance, want[:, 6:15].reshape(-1, 3, 3))
    assert mean.shape == (41, 3) and covariance.shape == (41, 3, 3)


def _fields(row):
    """tick SCALAR MODE K then tagged groups of hex floats."""
    out, tag = {}, None
    for item in row[4:]:
        if item[0].isalpha() and item not in ("inf", "nan"):
            tag = item
            out[tag] = []
        else:
            out[tag].append(item)
    return out


@pytest.mark.parametrize("scalar", ["float", "double", "fixed"])
def test_engine_tick_is_the_core_to_the_last_bit(scalar, trained, guides_file):
    rows = [r for r in _reference(guides_file) if r[0] == "tick" and r[1] == scalar]
    assert len(rows) == 3 * 200
    for mode in ("zero", "soft", "hard"):
        engine = pvg.Engine(trained, scalar=scalar)
        engine.mode = mode
        assert engine.mode == mode
        for row in (r for r in rows if r[2] == mode):
            f = _fields(row)
            out = engine.tick(_hex(f["q"]), _hex(f["qd"]))
            where = f"{scalar} {mode} tick {row[3]}"
            assert np.array_equal(out["torque_nm"], _hex(f["torque"])), where
            assert np.array_equal(out["force_n"], _hex(f["force"])), where
            assert np.array_equal(out["phase"], _hex(f["phase"])), where
            assert np.array_equal(out["weight"], _hex(f["weight"])), where
            assert out["faults"] == int(f["faults"][0]), where
    assert set(out) >= {"torque_nm", "gravity_nm", "force_n", "tool_position_m", "tool_velocity_mps", "phase",
                        "weight", "guide_force_n", "faults"}


def test_pack_and_inspect_match_the_cli(guides_file, tmp_path):
    image = pvg.pack(pvg.GuideSet.load(str(guides_file)), sequence=7, created_unix_s=0)
    out = tmp_path / "cli.img"
    subprocess.run([CLI, "pack", "--guides", str(guides_file), "--sequence", "7", "--created", "0", "-o", str(out)],
                   check=True, stdout=subprocess.DEVNULL)
    assert image == out.read_bytes()
    cli = json.loads(subprocess.run([CLI, "inspect", "--json", str(out)], capture_output=True, text=True,
                                    check=True).stdout)
    assert pvg.inspect(image, source=str(out)) == cli
    assert cli["verdict"]["reason"] == "ok"
    damaged = bytearray(image)
    damaged[-1] ^= 1
    assert pvg.inspect(bytes(damaged))["verdict"]["reason"] != "ok"


def test_read_logs(tmp_path):
    log, canlog = tmp_path / "run.csv", tmp_path / "run.candump"
    image = tmp_path / "g.img"
    subprocess.run([CLI, "pack", "--guides", str(Path(pvg.data_dir) / "guides" / "two_guides.json"), "--sequence",
                    "1", "--created", "0", "-o", str(image)], check=True, stdout=subprocess.DEVNULL)
    subprocess.run([CLI, "sim", "--image", str(image), "--profile", "pvg-e2e", "--mode", "soft", "--episodes", "1",
                    "--seed", "3", "--log", str(log), "--canlog", str(canlog)], check=True, stdout=subprocess.DEVNULL)
    run = pvg.read_sim_log(str(log))
    header = log.read_text().splitlines()[0].split(",")
    assert len(run) == len(log.read_text().splitlines()) - 1
    assert {"t_s", "q0_rad", "x_m", "w0_weight", "s1_phase", "fx_n", "hz_n", "tau6_nm", "error_m"} <= set(
        run.dtype.names)
    assert len(run.dtype.names) == len(header)
    last = log.read_text().splitlines()[-1].split(",")
    assert run["t_s"][-1] == float(last[header.index("t_s")])
    assert run["tau3_nm"][-1] == float(last[header.index("tau3")])

    frames = pvg.read_candump(str(canlog))
    assert len(frames) == len(canlog.read_text().splitlines())
    kinds = set(frames["kind"])
    assert {"SYNC", "FEEDBACK", "COMMAND", "HOST_STATUS"} <= kinds
    assert frames["protocol"].all()  # the simulated bus carries the protocol only
    sync = frames[frames["kind"] == "SYNC"]
    assert (np.diff(sync["time_s"]) > 0).all()
    feedback = frames[frames["kind"] == "FEEDBACK"]
    assert set(feedback["node"]) == set(range(1, 8))
    assert feedback["fd"].all() and feedback["brs"].all()


def test_errors_carry_the_cpp_message(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "pvg-guide-set", "version": 1, "guides": [{"id": "x"}]}')
    with pytest.raises(pvg.Error, match=r"bad\.json: /guides/0/id: "):
        pvg.GuideSet.load(str(bad))
    demo = np.loadtxt(DEMOS / "lower_shelf_01.csv", delimiter=",", skiprows=1)
    demo[5, 2] = np.nan
    with pytest.raises(pvg.Error, match=r"broken:7"):
        pvg.train([demo, demo + 0.01], names=["broken", "other"])
    with pytest.raises(pvg.Error, match="stiffness"):
        pvg.pack(pvg.GuideSet.from_json((Path(pvg.data_dir) / "guides" / "two_guides.json").read_text()),
                 params={"stiffness_n_per_m": -1})
    with pytest.raises(pvg.Error, match="scalar 'half'"):
        pvg.Engine(pvg.GuideSet.load(str(Path(pvg.data_dir) / "guides" / "two_guides.json")), scalar="half")
    log = tmp_path / "bad.candump"
    log.write_text("(1.000000) simcan0 080#\n(1.001000) simcan0 08G#00\n")
    with pytest.raises(pvg.Error, match=r"bad\.candump:2:"):
        pvg.read_candump(str(log))
    assert issubclass(pvg.Error, ValueError)
