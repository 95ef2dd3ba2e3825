"""The Python API as a Python user meets it: values checked when set, messages
that name Python calls (not command-line options), typed sweep columns,
pandas, and the gas and calibration studies next to the others (compared
with the command line and with closed forms)."""

import math
import re

import numpy as np
import pytest

import isusim
from conftest import isusim_binary, run_cli

# A command-line option in a message ("--set", "--vary", "--config", "--free", ...).
CLI_OPTION = re.compile(r"(?<![\w-])--[a-z]")


def message(excinfo) -> str:
    return str(excinfo.value)


def assert_speaks_python(text: str):
    assert not CLI_OPTION.search(text), f"a command-line option in a Python message: {text}"


# --- Config.set validates at once ------------------------------------------------


@pytest.mark.parametrize(
    "key, value, pattern",
    [
        ("damper.orifice_diameter", "4 kg", r"damper\.orifice_diameter"),  # a unit of another dimension
        ("damper.orifice_diameter", "1 m", r"damper\.orifice_diameter = 1 m \(= 1000 mm\): must be"),  # as given, then in mm
        ("damper.orifice_diameter", "four mm", r"damper\.orifice_diameter"),  # not a number
        ("spring.parallel", 2.5, r"spring\.parallel = 2\.5: must be a whole number"),
        ("damper.eta_model", "cubic", r"damper\.eta_model = \"cubic\": must be one of exact\|quadratic"),
        ("gas.charge_temperature", "-300 degC", r"gas\.charge_temperature"),
    ],
)
def test_set_rejects_a_bad_value_at_once(key, value, pattern):
    cfg = isusim.Config()
    before = cfg.get(key)
    with pytest.raises(isusim.InputError, match=pattern) as e:
        cfg.set(key, value)
    assert_speaks_python(message(e))
    assert cfg.get(key) == before  # the configuration is unchanged
    cfg.validate()


def test_set_accepts_what_resolve_accepts():
    # The bounds themselves (inclusive) and values with units are accepted by set and by validate.
    by = {k.key: k for k in isusim.key_table()}
    d1 = by["damper.orifice_diameter"]
    cfg = isusim.Config().set("damper.orifice_diameter", d1.min)
    assert cfg.get("damper.orifice_diameter") == repr(d1.min)
    isusim.Config().set("damper.orifice_diameter", "4.5 mm").validate()
    isusim.Config().set("damper.eta_model", "quadratic").validate()
    isusim.Config().set("spring.parallel", 4).validate()


def test_update_stops_at_the_first_bad_value():
    cfg = isusim.Config()
    with pytest.raises(isusim.InputError, match="damper.C1"):
        cfg.update({"damper.C3": 0.4, "damper.C1": "0.6 mm"})
    assert cfg.get("damper.C3") == "0.4"
    assert cfg.get("damper.C1") == "0.63"


# --- Messages speak Python ---------------------------------------------------------


def test_set_origin_names_the_call():
    cfg = isusim.Config().set("damper.orifice_diameter", "4.5 mm")
    assert cfg.origin("damper.orifice_diameter") == 'Config.set("damper.orifice_diameter", ...)'
    with pytest.raises(isusim.InputError) as e:
        isusim.Config().set("damper.orifice_diameter", "0.01 mm")
    assert 'from Config.set("damper.orifice_diameter", ...)' in message(e)
    assert_speaks_python(message(e))


def test_load_messages_name_the_call(tmp_path):
    with pytest.raises(isusim.InputError) as e:
        isusim.Config.load(tmp_path / "missing.toml")
    assert message(e).startswith(f'Config.load("{tmp_path / "missing.toml"}"): cannot open')
    assert_speaks_python(message(e))
    with pytest.raises(isusim.InputError, match="is a directory") as e:
        isusim.Config().merge_file(tmp_path)
    assert message(e).startswith("Config.merge_file(")
    assert_speaks_python(message(e))
    good = tmp_path / "unit.toml"
    good.write_text('[damper]\norifice_diameter = "5 mm"\n')
    assert isusim.Config(good).get("damper.orifice_diameter") == "5 mm"


def test_sweep_messages_name_the_call():
    with pytest.raises(isusim.InputError) as e:
        isusim.sweep(vary={"damper.orifice_diameter": "3 mm:6 mm"})
    assert message(e).startswith("sweep(vary=...)")
    assert_speaks_python(message(e))
    with pytest.raises(isusim.InputError) as e:
        isusim.sweep(vary={"damper.orifice_diam": ["3 mm"]})
    assert_speaks_python(message(e))
    # A value out of range fails its case; the row's message names the call.
    t = isusim.sweep(vary={"damper.orifice_diameter": ["4 mm", "0.01 mm"]}, threads=1)["sweep"]
    assert list(t["status"]) == ["ok", "error"]
    assert "from sweep(vary=...)" in t["error"][1]
    assert_speaks_python(t["error"][1])


# --- Typed sweep columns and pandas ---------------------------------------------------


def test_sweep_columns_have_the_types_of_their_values():
    t = isusim.sweep(vary={"damper.orifice_diameter": ["3 mm", "5 mm"], "spring.parallel": [2, 3]}, threads=1)["sweep"]
    for name, col in t.items():
        assert isinstance(col, np.ndarray), name
        if name in ("status", "error"):
            assert col.dtype.kind == "U", name
        elif name in ("cracked", "choked") or col.dtype == np.bool_:
            assert col.dtype == np.bool_, name
        elif name in ("case", "events", "spring.parallel"):
            assert col.dtype == np.int64, name
        else:
            assert col.dtype == np.float64, name
    assert t["cracked"].dtype == np.bool_
    assert t["case"].dtype == np.int64 and list(t["case"]) == [0, 1, 2, 3]
    assert t["events"].dtype == np.int64
    assert t["spring.parallel"].dtype == np.int64 and list(t["spring.parallel"]) == [2, 3, 2, 3]
    # Each row's booleans and counts are those of the cycle run alone.
    for i in range(4):
        s = isusim.cycle(isusim.Config().update({"damper.orifice_diameter": float(t["damper.orifice_diameter_m"][i]),
                                                 "spring.parallel": int(t["spring.parallel"][i])}),
                         samples=False).summary
        assert bool(t["cracked"][i]) is s["cracked"]
        assert int(t["events"][i]) == len(s["events"])
    # The paper's finding: 3 mm cracks at 0.5 Hz, 5 mm does not (built-in unit).
    assert list(t["cracked"][t["spring.parallel"] == 3]) == [True, False]


def test_failed_cases_are_masked_not_false():
    t = isusim.sweep(vary={"spring.inner_diameter": ["31 mm", "70 mm"]}, threads=1)["sweep"]
    assert list(t["status"]) == ["ok", "error"]
    for name in ("cracked", "events"):
        col = t[name]
        assert isinstance(col, np.ma.MaskedArray), name
        assert list(np.ma.getmaskarray(col)) == [False, True], name
    assert t["cracked"].dtype == np.bool_ and t["events"].dtype == np.int64
    assert t["case"].dtype == np.int64 and not isinstance(t["case"], np.ma.MaskedArray)
    assert np.isnan(t["energy_J"][1])
    # Every case failed: the same types, everything masked.
    bad = isusim.sweep(vary={"spring.inner_diameter": ["70 mm", "80 mm"]}, threads=1)["sweep"]
    assert bad["cracked"].dtype == np.bool_ and np.ma.getmaskarray(bad["cracked"]).all()
    assert bad["events"].dtype == np.int64 and np.ma.getmaskarray(bad["events"]).all()
    assert bad["energy_J"].dtype == np.float64 and np.isnan(bad["energy_J"]).all()


def test_to_pandas():
    pd = pytest.importorskip("pandas")
    r = isusim.sweep(vary={"spring.inner_diameter": ["31 mm", "70 mm"]}, threads=1)
    df = r.to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == list(r["sweep"])
    assert len(df) == 2
    assert df["case"].dtype == np.int64
    assert str(df["cracked"].dtype) == "boolean" and df["cracked"].isna().tolist() == [False, True]
    assert str(df["events"].dtype) == "Int64" and df["events"].isna().tolist() == [False, True]
    assert df["energy_J"].dtype == np.float64 and math.isnan(df["energy_J"][1])
    assert df["status"].tolist() == ["ok", "error"]
    c = isusim.cycle(isusim.Config().set("simulation.samples_per_cycle", 400))
    with pytest.raises(ValueError, match="cycle, events"):
        c.to_pandas()  # two tables: name one
    cyc = c.to_pandas("cycle")
    np.testing.assert_array_equal(cyc["F_w_N"].to_numpy(), c["cycle"]["F_w_N"])
    ok = isusim.sweep(vary={"motion.frequency": [0.5, 1.0]}, threads=1).to_pandas()
    assert ok["cracked"].dtype == np.bool_ and ok["events"].dtype == np.int64
    assert isinstance(isusim.table_to_pandas(c["events"]), pd.DataFrame)


def test_to_pandas_without_pandas_says_how_to_get_it(monkeypatch):
    import builtins

    real_import = builtins.__import__

    def no_pandas(name, *args, **kwargs):
        if name == "pandas" or name.startswith("pandas."):
            raise ImportError("No module named 'pandas'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_pandas)
    with pytest.raises(ImportError, match="python3-pandas"):
        isusim.static(points=5).to_pandas()


# --- parse_quantity with the dimension names of the key table ----------------------


def test_parse_quantity_documented_example():
    assert isusim.parse_quantity("120 L/min", "flow") == pytest.approx(120e-3 / 60, rel=1e-15)
    assert isusim.parse_quantity("4.5 mm", "length") == pytest.approx(4.5e-3, rel=1e-15)
    assert isusim.parse_quantity(0.002, "flow") == 0.002  # a bare number is SI
    for k in isusim.key_table():  # every dimension name of the key table is accepted
        if k.dimension not in ("choice", "list of lengths") and k.default is not None:
            isusim.parse_quantity(k.default, k.dimension, k.key)
    with pytest.raises(isusim.InputError, match="unknown dimension \"furlong\".*flow"):
        isusim.parse_quantity("1", "furlong")
    with pytest.raises(isusim.InputError, match="flow"):
        isusim.parse_quantity("3 mm", "flow")


# --- isusim.gas ----------------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs, cli",
    [
        ({}, []),
        ({"pressure": "10 MPa", "temperature": "293.15 K", "compress": 2.6337},
         ["--pressure", "10 MPa", "--temperature", "293.15 K", "--compress", "2.6337"]),
        ({"pressure": 20e6, "temperature": "40 degC", "compress": "1.5", "process": "isothermal"},
         ["--pressure", "20000000", "--temperature", "40 degC", "--compress", "1.5", "--process", "isothermal"]),
    ],
)
def test_gas_equals_the_command_line(kwargs, cli, tmp_path):
    want, _ = run_cli("gas", tmp_path, {}, cli)
    got = isusim.gas(**kwargs)
    assert isinstance(got, isusim.Result)
    assert got.summary == want
    assert list(got.summary) == list(want)


def test_gas_is_ideal_at_low_pressure():
    # At 0.1 MPa and 300 K nitrogen is an ideal gas within 0.1 %: rho = p M / (R T),
    # w = sqrt(gamma R T / M) with gamma = 1.4; an isothermal compression by 2 doubles p.
    M, R = 0.0280134, 8.314462618
    s = isusim.gas(pressure="0.1 MPa", temperature="300 K", compress=2, process="isothermal").summary
    assert s["density_kg_m3"] == pytest.approx(1e5 * M / (R * 300), rel=1e-3)
    assert s["compressibility"] == pytest.approx(1.0, abs=1e-3)
    assert s["speed_of_sound_m_s"] == pytest.approx(math.sqrt(1.4 * R * 300 / M), rel=2e-3)
    assert s["end_pressure_Pa"] == pytest.approx(2e5, rel=1e-3)
    assert s["end_temperature_K"] == pytest.approx(300, rel=1e-12)
    # The configured charge by default, like the command line.
    cfg = isusim.Config().set("gas.charge_pressure", "12 MPa").set("gas.charge_temperature", "310 K")
    d = isusim.gas(cfg).summary
    assert (d["pressure_Pa"], d["temperature_K"]) == (pytest.approx(12e6, rel=1e-9), pytest.approx(310, rel=1e-12))


def test_gas_bad_arguments_name_the_argument():
    for kwargs, name in [({"pressure": "10 mm"}, "pressure"), ({"temperature": "5 MPa"}, "temperature"),
                         ({"compress": 0}, "compress"), ({"compress": "-1"}, "compress"),
                         ({"compress": 2, "process": "polytropic"}, "process")]:
        with pytest.raises(isusim.InputError, match=name) as e:
            isusim.gas(**kwargs)
        assert_speaks_python(message(e))
    with pytest.raises(isusim.InputError) as e:
        isusim.gas(pressure="10 MPa", temperature="50 K")  # below the equation of state's range
    assert_speaks_python(message(e))


# --- isusim.calibrate ------------------------------------------------------------------


@pytest.fixture(scope="module")
def bench_csv(tmp_path_factory):
    """Noise-free bench data of the model with C1 = 0.63, C3 = 0.35 (the command line's generator)."""
    import subprocess

    out = tmp_path_factory.mktemp("bench")
    subprocess.run([isusim_binary(), "damper", "--bench", "--noise", "0", "--points", "12", "-o", str(out)],
                   check=True, capture_output=True, timeout=120)
    return out / "bench.csv"


def test_calibrate_recovers_the_coefficients_and_equals_the_command_line(bench_csv, tmp_path):
    start = {"damper.C1": "0.5", "damper.C3": "0.5"}
    want, _ = run_cli("calibrate", tmp_path, start, [str(bench_csv)])
    got = isusim.calibrate(bench_csv, isusim.Config().update(start))
    assert got.summary["C1"] == pytest.approx(0.63, rel=1e-6)  # the data's coefficients
    assert got.summary["C3"] == pytest.approx(0.35, rel=1e-6)
    timing = {"fit_time_s"}
    assert {k: v for k, v in got.summary.items() if k not in timing} == \
        {k: v for k, v in want.items() if k not in timing}
    assert list(got.summary) == list(want)
    np.testing.assert_array_equal(got["calibration"]["residual_Pa"].shape, (got.summary["points"],))
    # The calibrated configuration: the fitted values set, otherwise the input.
    assert isinstance(got.config, isusim.Config)
    cal = isusim.Config.empty().merge_toml((tmp_path / "calibrated.toml").read_text(), "cli")
    for key in ("damper.C1", "damper.C3", "damper.C2", "damper.orifice_diameter"):
        assert isusim.parse_quantity(got.config.get(key), "dimensionless" if "C" in key else "length") == \
            isusim.parse_quantity(cal.get(key), "dimensionless" if "C" in key else "length"), key


def test_calibrate_free_and_joint(bench_csv):
    r = isusim.calibrate(bench_csv, free=["spring.friction"], joint=True)
    assert r.summary["method"] == "joint"
    assert [p["key"] for p in r.summary["parameters"]] == ["damper.C1", "damper.C3", "spring.friction"]
    assert r.summary["C1"] == pytest.approx(0.63, rel=1e-5)


def test_calibrate_messages_speak_python(bench_csv, tmp_path):
    cases = [
        ({"free": ["gas.column_length"]}, "calibrate(free=...)"),
        ({"free": "damper.C2"}, "calibrate(free=...)"),  # a string is one key, not its letters
        ({"pressure_sign": "both"}, "pressure_sign"),
    ]
    for kwargs, pattern in cases:
        with pytest.raises(isusim.InputError) as e:
            isusim.calibrate(bench_csv, **kwargs)
        assert pattern in message(e), message(e)
        assert_speaks_python(message(e))
    with pytest.raises(isusim.InputError, match="cannot open") as e:
        isusim.calibrate(tmp_path / "missing.csv")
    assert_speaks_python(message(e))
    with pytest.raises(isusim.InputError) as e:
        isusim.calibrate(bench_csv, free=["damper.C2"])  # changes the drop before cracking: needs joint
    assert "joint=True" in message(e)
    assert_speaks_python(message(e))
