"""The paper reproduction runs end to end and writes every file."""

import json
import os
import subprocess
import sys
import time

FILES = [
    "report.html", "findings.json", "config.toml",
    "fig11_damper.png", "fig11_damper.svg", "fig12a_orbits_frequency.png", "fig12a_orbits_frequency.svg",
    "fig12b_orbits_orifice.png", "fig12b_orbits_orifice.svg", "fig13a_crack_flow.png", "fig13a_crack_flow.svg",
    "fig13b_energy.png", "fig13b_energy.svg",
    "fig11_damper_full.csv", "fig11_damper_zoom.csv", "fig12a_orbits.csv", "fig12a_events.csv",
    "fig12b_orbits.csv", "fig12b_events.csv", "fig13_sweep.csv", "fig13a_crack_flow.csv", "fig13b_energy.csv",
    # the unit in the time domain (docs/model.md §11)
    "dynamics_bode.png", "dynamics_bode.svg", "dynamics_force_velocity.png", "dynamics_force_velocity.svg",
    "dynamics_response.csv", "dynamics_force_velocity.csv", "dynamics.json",
]


def test_paper_writes_every_file(tmp_path):
    out = tmp_path / "paper"
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-m", "isusim", "paper", "--out", str(out), "--threads", "2"],
                       capture_output=True, text=True, timeout=240)
    elapsed = time.perf_counter() - t0
    assert p.returncode == 0, p.stderr
    assert f"report: {out / 'report.html'}" in p.stdout
    for name in FILES:
        assert (out / name).is_file() and os.path.getsize(out / name) > 0, name
    found = json.loads((out / "findings.json").read_text())
    assert [f["number"] for f in found] == [1, 2, 3, 4, 5]
    assert all(isinstance(f["shown"], bool) and f["numbers"] for f in found)
    report = (out / "report.html").read_text()
    for name in FILES:
        if name.endswith(".png"):
            assert f"src='{name}'" in report
    assert "[damper]" in report and "assumed" in report
    assert "Validity: cavitation" in report and "No case cavitates" in report  # the paper's cases hold
    # The oil-column finding, computed from the response (docs/model.md §11), in the report and on stdout.
    dyn = json.loads((out / "dynamics.json").read_text())
    assert dyn["shown"] is True and 0.1 < dyn["corner_Hz"] < 20
    assert "the oil column" in report and "time domain: shown" in p.stdout
    print(f"paper run: {elapsed:.1f} s")


def test_paper_bad_input_exits_2(tmp_path):
    p = subprocess.run([sys.executable, "-m", "isusim", "paper", "--out", str(tmp_path),
                        "--set", "spring.inner_diameter=70 mm"], capture_output=True, text=True, timeout=60)
    assert p.returncode == 2
    assert p.stderr.startswith("isusim: error: spring.inner_diameter = 70 mm")
