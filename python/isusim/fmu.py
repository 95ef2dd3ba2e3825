"""The unit as a co-simulation FMU (docs/fmu.md): the archive ``isusim fmu``
writes, from a Config::

    import isusim
    isusim.fmu(isusim.Config().set("damper.orifice_diameter", "4.5 mm"), "isu.fmu")        # FMI 3.0
    isusim.fmu(path="isu2.fmu", fmi=2)                                                      # FMI 2.0
"""

from __future__ import annotations

import os

from . import _isusim

__all__ = ["fmu"]


def fmu(cfg=None, path: str = "isusim.fmu", fmi: int = 3) -> dict:
    """Writes the FMU archive of configuration `cfg` (the built-in unit if
    None) to `path`, for FMI 3.0 (`fmi=3`) or 2.0 (`fmi=2`) co-simulation,
    byte for byte what ``isusim fmu -c ... -o path --fmi N`` writes. Returns
    {"fmu": path, "fmi_version": "3.0" or "2.0", "size_bytes": ...}."""
    from . import __version__, _native  # late: this module is part of the package

    if fmi not in (2, 3) or isinstance(fmi, bool):
        raise _isusim.InputError(f"fmu(fmi={fmi!r}): the FMI version must be 2 or 3")
    size = _isusim.fmu(_native(cfg), os.fspath(path), int(fmi), os.path.dirname(os.path.abspath(__file__)),
                       __version__)
    return {"fmu": os.fspath(path), "fmi_version": f"{fmi}.0", "size_bytes": int(size)}
