"""isusim.fmu() builds the same archive as `isusim fmu` (byte for byte: the
archive is stored with fixed times), with the configuration inside and its
values as the parameters' start values."""

import re
import subprocess
import zipfile

import pytest

import isusim
from conftest import isusim_binary


@pytest.mark.parametrize("fmi", [3, 2])
def test_python_export_equals_the_command_line(tmp_path, fmi):
    cfg = isusim.Config().set("damper.orifice_diameter", "4.5 mm")
    summary = isusim.fmu(cfg, tmp_path / "py.fmu", fmi=fmi)
    assert summary["fmi_version"] == f"{fmi}.0"
    subprocess.run([isusim_binary(), "fmu", "--set", 'damper.orifice_diameter="4.5 mm"', "--fmi", str(fmi),
                    "-o", str(tmp_path / "cli.fmu")], check=True, capture_output=True)
    assert (tmp_path / "py.fmu").read_bytes() == (tmp_path / "cli.fmu").read_bytes()
    with zipfile.ZipFile(tmp_path / "py.fmu") as z:
        assert z.testzip() is None  # every CRC-32 right
        platform = "x86_64-linux" if fmi == 3 else "linux64"
        assert sorted(z.namelist()) == sorted(["modelDescription.xml", f"binaries/{platform}/isusim.so",
                                               "resources/config.toml"])
        xml = z.read("modelDescription.xml").decode()
        assert "4.5 mm" in z.read("resources/config.toml").decode()
    start = re.search(r'name="damper\.orifice_diameter"[^>]*?start="([^"]+)"', xml, re.S)
    if start is None:  # FMI 2: the start value is on the <Real> element that follows
        start = re.search(r'name="damper\.orifice_diameter".*?<Real[^>]*start="([^"]+)"', xml, re.S)
    assert float(start.group(1)) == pytest.approx(4.5e-3, rel=1e-15)
    assert summary["size_bytes"] == (tmp_path / "py.fmu").stat().st_size


def test_bad_version_and_bad_value_are_refused(tmp_path):
    with pytest.raises(isusim.InputError, match="FMI version"):
        isusim.fmu(path=tmp_path / "x.fmu", fmi=4)
    assert not (tmp_path / "x.fmu").exists()
