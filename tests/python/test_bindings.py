"""The Python API: types, configuration handling, errors, and the results
checked against closed-form identities of docs/model.md (not against the code)."""

import math

import numpy as np
import pytest

import isusim


def test_error_types():
    assert issubclass(isusim.InputError, ValueError)
    assert issubclass(isusim.NumericalError, RuntimeError)
    assert isusim.InputError.__module__ == "isusim"


def test_quantity_text_and_si_number_agree():
    a = isusim.cycle(isusim.Config().set("damper.orifice_diameter", "4.5 mm"), samples=False)
    b = isusim.cycle(isusim.Config().set("damper.orifice_diameter", 0.0045), samples=False)
    # "4.5 mm" is 4.5 * 1e-3, which may differ from 0.0045 in the last bit.
    assert set(a.summary) == set(b.summary)
    for k, v in a.summary.items():
        if isinstance(v, float):
            assert v == pytest.approx(b.summary[k], rel=1e-12), k
    assert a.summary["cracked"] == b.summary["cracked"]
    assert len(a.summary["events"]) == len(b.summary["events"])


def test_unknown_key_names_it():
    with pytest.raises(isusim.InputError, match="damper.orifice_diam"):
        isusim.Config().set("damper.orifice_diam", "4 mm")


def test_inner_diameter_above_outer_names_the_parameter():
    cfg = isusim.Config().set("spring.inner_diameter", "70 mm")
    with pytest.raises(isusim.InputError, match=r"spring\.inner_diameter = 70 mm"):
        cfg.validate()
    for study in (isusim.spring, isusim.damper, isusim.cycle, isusim.static):
        with pytest.raises(isusim.InputError, match=r"spring\.inner_diameter"):
            study(cfg)


def test_argument_errors_name_the_argument():
    with pytest.raises(isusim.InputError, match="points"):
        isusim.static(points=1)
    with pytest.raises(isusim.InputError, match="max_flow"):
        isusim.damper(max_flow="0 L/min")
    with pytest.raises(isusim.InputError, match="max_flow"):
        isusim.damper(max_flow="3 mm")  # wrong dimension
    with pytest.raises(isusim.InputError, match="points_per_leg"):
        isusim.damper(points_per_leg=0)
    with pytest.raises(isusim.InputError, match="threads"):
        isusim.sweep(vary={"motion.frequency": [0.5]}, threads=0)
    with pytest.raises(isusim.InputError, match="unknown key"):
        isusim.sweep(vary={"motion.freq": [0.5]})
    with pytest.raises(TypeError):
        isusim.cycle("not a config")


def test_key_table():
    keys = isusim.key_table()
    names = [k.key for k in keys]
    assert len(names) == len(set(names))
    assert {k.source for k in keys} <= {"paper", "specification", "assumed", "numerical"}
    by = {k.key: k for k in keys}
    d1 = by["damper.orifice_diameter"]
    assert (d1.dimension, d1.si_unit, d1.default, d1.source) == ("length", "m", "4 mm", "paper")
    assert d1.min == 5e-4 and d1.min_inclusive  # 0.5 mm: a drilled orifice (the key table's reason)
    assert by["linkage.arm_length"].source == "assumed"
    assert by["damper.eta_model"].choices == ("exact", "quadratic")
    assert by["gas.static_load"].exclusive_with == "gas.charge_pressure"
    cfg = isusim.Config()
    for k in keys:  # the built-in configuration holds every default (TOML may respell 1.0 as 1)
        if k.applies_when is not None:  # conditional keys take their default from the table
            continue
        if k.default is None:
            assert cfg.get(k.key) is None, k.key
        elif k.dimension in ("choice", "list of lengths"):  # a list is held as its comma-separated text
            assert cfg.get(k.key) == k.default, k.key
        else:
            assert isusim.parse_quantity(cfg.get(k.key), k.dimension, k.key) == \
                isusim.parse_quantity(k.default, k.dimension, k.key), k.key


def test_exclusive_pair_and_unset():
    cfg = isusim.Config().set("motion.max_velocity", "1 m/s")
    assert cfg.get("motion.frequency") is None
    assert cfg.origin("motion.max_velocity") == 'Config.set("motion.max_velocity", ...)'
    s = isusim.cycle(cfg, samples=False).summary
    fj, fr = 0.3627, 0.1202
    assert s["frequency_Hz"] == pytest.approx(1.0 / (math.pi * (fj + fr)), rel=1e-12)  # Eq. 10
    assert isusim.Config().unset("damper.C1").get("damper.C1") is None
    with pytest.raises(isusim.InputError, match="damper.C1"):
        isusim.Config().unset("damper.C1").validate()


def test_toml_round_trip_and_files(tmp_path):
    cfg = isusim.Config().update({"damper.orifice_diameter": "4.5 mm", "motion.frequency": "0.7 Hz"})
    back = isusim.Config.empty().merge_toml(cfg.to_toml(), "round-trip")
    assert isusim.cycle(back, samples=False).summary == isusim.cycle(cfg, samples=False).summary
    path = tmp_path / "unit.toml"
    path.write_text('[damper]\norifice_diameter = "5 mm"\n')
    loaded = isusim.Config.load(path)
    assert loaded.get("damper.orifice_diameter") == "5 mm"
    assert loaded.origin("damper.orifice_diameter").startswith(str(path))
    bad = tmp_path / "bad.toml"
    bad.write_text("[damper]\norifice_diameter = = 3\n")
    with pytest.raises(isusim.InputError, match="bad.toml:2"):
        isusim.Config.load(bad)
    with pytest.raises(isusim.InputError, match="cannot open"):
        isusim.Config.load(tmp_path / "missing.toml")


def test_table_types():
    r = isusim.cycle(isusim.Config().set("simulation.samples_per_cycle", 400))
    c = r["cycle"]
    assert len(c["t_s"]) == 401  # N + 1 samples (docs/model.md §7)
    assert c["F_w_N"].dtype == np.float64
    assert c["mode"].dtype.kind == "U"
    assert set(c["mode"]) <= {"closed", "jounce-loading", "jounce-unloading", "jounce-deadband", "jounce-choked",
                              "rebound-loading", "rebound-unloading", "rebound-deadband", "rebound-choked"}
    assert r["events"]["type"].dtype.kind == "U"


def test_wheel_motion_is_eq9():
    r = isusim.cycle()
    c = r["cycle"]
    fj, fr, f = 0.3627, 0.1202, 0.5
    A = (fj + fr) / 2
    phi = math.asin((fj - fr) / (fj + fr))
    W = A * np.sin(2 * math.pi * f * c["t_s"] - phi) + (fj - fr) / 2
    np.testing.assert_allclose(c["W_D_m"], W, rtol=0, atol=1e-12)
    assert c["t_s"][-1] == pytest.approx(1 / f, rel=1e-12)


def test_energy_is_orbit_area():
    r = isusim.cycle()
    c = r["cycle"]
    W, F = c["W_D_m"], c["F_w_N"]
    area = float(np.sum(0.5 * (F[1:] + F[:-1]) * np.diff(W)))  # Eq. 25, trapezoidal
    assert r.summary["energy_J"] == pytest.approx(area, rel=1e-9)
    assert area > 0


def _geometry():
    do, di = 0.063, 0.031
    r_eq = (do**3 - di**3) / (3 * (do**2 - di**2))
    return do, di, {"jounce": do - 2 * r_eq, "rebound": 2 * r_eq - di}


def test_cracking_flow_closed_form():
    # Q_cra = C1 A1 sqrt(2 F_pre / (rho K)), K = (pi/4) a (d_o + d_i) (docs/model.md §6).
    do, di, lever = _geometry()
    f_pre = isusim.spring().summary["pre_load_loading_N"]
    for d1 in (3e-3, 4e-3, 5e-3):
        s = isusim.damper(isusim.Config().set("damper.orifice_diameter", d1), points_per_leg=4).summary
        for d in ("jounce", "rebound"):
            K = math.pi / 4 * lever[d] * (do + di)
            q = 0.63 * math.pi * d1**2 / 4 * math.sqrt(2 * f_pre / (947.0 * K))
            assert s[f"crack_flow_{d}_m3_s"] == pytest.approx(q, rel=1e-12)
            assert s[f"lever_{d}_m"] == pytest.approx(lever[d], rel=1e-12)


def test_pre_load_closed_form():
    # Almen-Laszlo (Eq. 12) for one spring at s_pre / n_s, n_p in parallel, loading friction (Eq. 13).
    E, nu, t, h, do, di = 204e9, 0.3, 1.8e-3, 2.35e-3, 0.063, 0.031
    z = do / di
    K1 = ((z - 1) / z) ** 2 / (math.pi * ((z + 1) / (z - 1) - 2 / math.log(z)))
    s = 2.35e-3 / 2
    Fs = 4 * E * t**3 * s / ((1 - nu**2) * K1 * do**2) * ((h / t - s / t) * (h / t - s / (2 * t)) + 1)
    mu_load = 1 + (1 - 3) * 0.0012
    got = isusim.spring().summary
    assert got["pre_load_loading_N"] == pytest.approx(3 * Fs / mu_load, rel=1e-12)
    assert got["almen_K1"] == pytest.approx(K1, rel=1e-12)


def test_closed_valve_is_eq19():
    r = isusim.damper(max_flow="60 L/min", points_per_leg=50)
    t = r["damper"]
    closed = t["mode"] == "closed"
    assert closed.all()  # 60 L/min is below both cracking flows at d1 = 4 mm
    A1, A2 = math.pi * 0.004**2 / 4, math.pi * 0.028**2 / 4
    q = t["flow_m3_s"]
    p = 947.0 / 2 * (1 / (0.63 * A1) ** 2 + 1 / (1.0 * A2) ** 2) * q * np.abs(q)
    np.testing.assert_allclose(t["pressure_drop_Pa"], p, rtol=1e-12, atol=1e-6)


def test_damper_default_max_flow():
    s = isusim.damper(points_per_leg=4).summary
    assert s["max_flow_m3_s"] == pytest.approx(1.2 * max(s["choke_flow_jounce_m3_s"], s["choke_flow_rebound_m3_s"]),
                                               rel=1e-15)


def test_sweep_equals_separate_cycles():
    base = isusim.Config().set("simulation.samples_per_cycle", 600)
    sw = isusim.sweep(base, vary={"damper.orifice_diameter": "3 mm:6 mm:4", "motion.frequency": [0.5, "1 Hz"]},
                      threads=2)
    t = sw["sweep"]
    assert sw.summary == {"cases": 8, "ok": 8, "failed": 0, "threads": 2}
    assert list(t["case"]) == list(range(8))
    for i in range(8):
        d1, f = t["damper.orifice_diameter_m"][i], t["motion.frequency_Hz"][i]
        s = isusim.cycle(base.with_values({"damper.orifice_diameter": float(d1), "motion.frequency": float(f)}),
                         samples=False).summary
        assert t["energy_J"][i] == s["energy_J"]
        assert t["wheel_force_max_N"][i] == s["wheel_force_max_N"]
        assert t["flow_min_m3_s"][i] == s["flow_min_m3_s"]
        assert t["crack_flow_rebound_m3_s"][i] == s["crack_flow_rebound_m3_s"]
        assert t["cracked"][i] == s["cracked"]
        assert t["events"][i] == len(s["events"])
    # The last axis varies fastest; values as given.
    np.testing.assert_allclose(t["damper.orifice_diameter_m"], np.repeat([3e-3, 4e-3, 5e-3, 6e-3], 2), rtol=1e-15)
    np.testing.assert_array_equal(t["motion.frequency_Hz"], np.tile([0.5, 1.0], 4))


def test_sweep_threads_do_not_change_rows():
    vary = {"motion.frequency": "0.4 Hz:1.2 Hz:9"}
    a = isusim.sweep(vary=vary, threads=1)["sweep"]
    b = isusim.sweep(vary=vary, threads=2)["sweep"]
    for k in a:
        np.testing.assert_array_equal(a[k], b[k])


def test_sweep_failed_case_is_nan_with_message():
    t = isusim.sweep(vary={"spring.inner_diameter": ["31 mm", "70 mm"]}, threads=1)["sweep"]
    assert list(t["status"]) == ["ok", "error"]
    assert t["energy_J"].dtype == np.float64 and np.isnan(t["energy_J"][1]) and t["energy_J"][0] > 0
    assert "spring.inner_diameter = 70 mm" in t["error"][1]
    all_bad = isusim.sweep(vary={"spring.inner_diameter": ["70 mm"]}, threads=1)["sweep"]
    assert np.isnan(all_bad["energy_J"]).all()


def test_paper_findings_helpers():
    from isusim.paper import orbit_area_J, strictly_decreasing, strictly_increasing

    assert strictly_increasing([1, 2, 3]) and not strictly_increasing([1, 1, 2])
    assert strictly_decreasing([3, 2, 1]) and not strictly_decreasing([3, 3])
    # Unit square traversed clockwise in (W, F): the upper side going right, area 1.
    assert orbit_area_J(np.array([0.0, 1.0, 1.0, 0.0]), np.array([1.0, 1.0, 0.0, 0.0])) == pytest.approx(1.0)
