"""The unit in the time domain (docs/model.md §11): runs, frequency responses
and the two plots a damper test rig produces.

    import isusim
    r = isusim.transient(isusim.Config().set("motion.kind", "chirp"))
    r.summary["energy_balance_residual_J"]; r["transient"]["p_m_Pa"]
    fr = isusim.response(frequencies="0.1 Hz:20 Hz:30", amplitude="10 mm")
    fr["response"]["stiffness_N_m"], fr["response"]["loss_angle_deg"]

The figure helpers take matplotlib's pyplot (imported by the caller, e.g.
with the Agg backend) and return the Figure.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Iterable, Optional, Sequence, Union

import numpy as np

from . import _isusim

Value = Union[str, int, float]

__all__ = [
    "transient",
    "response",
    "force_velocity",
    "ForceVelocity",
    "stiffening_finding",
    "StiffeningFinding",
    "bode_figure",
    "force_velocity_figure",
]


def _api():
    # The Config and Result types of the package (imported late: this module is part of it).
    from . import Config, Result, _native, _quantity, _table
    return Config, Result, _native, _quantity, _table


def transient(cfg=None, samples: bool = True):
    """The configured wheel motion (motion.kind) through the time-domain unit
    (`isusim transient`): tables "transient" (the samples, unless
    samples=False) and "events"; the summary has the keys of `isusim transient --json`."""
    _, Result, _native, _, _table = _api()
    summary, tables = _isusim.transient(_native(cfg), bool(samples))
    return Result(json.loads(summary), {stem: _table(cols) for stem, cols in tables.items()})


def response(cfg=None, frequencies: Union[str, Iterable[Value]] = "0.1 Hz:20 Hz:30", amplitude: Value = "10 mm",
             threads: Optional[int] = None):
    """The steady periodic response to a sine about SP (`isusim response`).

    `frequencies`: "FROM:TO:COUNT" (log-spaced, both ends) or "F1,F2,..." as
    text, or a sequence of numbers (Hz) or texts; `amplitude`: text with a
    unit or metres. Table "response" (the columns of response.csv); summary
    {"points": [...], "static_stiffness_N_m", "oil_column_stiffness_N_m", ...}.
    """
    _, Result, _native, _quantity, _table = _api()
    if isinstance(frequencies, str):
        listed, text = [], frequencies
    else:
        listed, text = [_quantity(f) for f in frequencies], None
        if not listed:
            raise _isusim.InputError("response(frequencies=...): give at least one frequency")
    summary, tables = _isusim.response(_native(cfg), listed, text, _quantity(amplitude), threads)
    return Result(json.loads(summary), {stem: _table(cols) for stem, cols in tables.items()})


@dataclass
class ForceVelocity:
    """The force-velocity characteristic: one sine per amplitude at one frequency."""

    frequency_Hz: float
    amplitude_m: np.ndarray
    peak_velocity_m_s: np.ndarray
    damping_force_jounce_N: np.ndarray   #: F_w - static force at W_D = 0 moving up at the peak velocity
    damping_force_rebound_N: np.ndarray  #: the same moving down (negative)
    force_max_N: np.ndarray
    force_min_N: np.ndarray
    energy_J: np.ndarray
    cracked: np.ndarray

    def table(self) -> dict:
        return {"amplitude_m": self.amplitude_m, "peak_velocity_m_s": self.peak_velocity_m_s,
                "damping_force_jounce_N": self.damping_force_jounce_N,
                "damping_force_rebound_N": self.damping_force_rebound_N, "force_max_N": self.force_max_N,
                "force_min_N": self.force_min_N, "energy_J": self.energy_J,
                "cracked": np.where(self.cracked, "true", "false")}


def force_velocity(cfg=None, frequency: Value = "2 Hz",
                   amplitudes: Sequence[Value] = ("2 mm", "5 mm", "10 mm", "15 mm", "20 mm", "30 mm", "40 mm"),
                   threads: Optional[int] = None) -> ForceVelocity:
    """Peak force against peak velocity over amplitudes, as a damper rig
    measures it: at each amplitude the response to a sine of `frequency`; the
    damping force is the wheel force at mid-stroke (W_D = 0) at the peak
    velocity 2 pi f A minus the static force."""
    rows = [response(cfg, [frequency], a, threads) for a in amplitudes]
    pts = [r.summary["points"][0] for r in rows]
    col = lambda k: np.array([p[k] for p in pts], dtype=float)  # noqa: E731
    return ForceVelocity(pts[0]["frequency_Hz"], col("amplitude_m"), col("peak_velocity_m_s"),
                         col("damping_force_jounce_N"), col("damping_force_rebound_N"), col("force_max_N"),
                         col("force_min_N"), col("energy_J"), np.array([p["cracked"] for p in pts], dtype=bool))


@dataclass
class StiffeningFinding:
    """Whether the stiffness and loss angle show the oil column stiffening the
    unit above the damper's corner, computed from a frequency response."""

    shown: bool
    corner_Hz: float                 #: where the loss angle peaks (the damper's corner)
    loss_angle_at_corner_deg: float
    loss_angle_at_top_deg: float
    stiffness_low_N_m: float         #: at the lowest frequency
    stiffness_at_corner_N_m: float
    stiffness_top_N_m: float         #: at the highest frequency
    static_stiffness_N_m: float      #: w -> 0 limit of the linearised unit
    oil_column_stiffness_N_m: float  #: w -> infinity limit: the damper blocked, the oil column the spring
    criterion: str
    numbers: list = field(default_factory=list)  # (label, value text)


def stiffening_finding(resp) -> StiffeningFinding:
    """From a response result: the loss angle has a peak inside the range (the
    damper's corner); above it the stiffness rises and the loss angle falls at
    every frequency; and the stiffness at the top frequency has passed the
    geometric mean of the static and the oil column stiffness (the oil
    column, not the gas, carries the unit there)."""
    t = resp.tables["response"]
    f = np.asarray(t["frequency_Hz"], dtype=float)
    K = np.asarray(t["stiffness_N_m"], dtype=float)
    phi = np.asarray(t["loss_angle_deg"], dtype=float)
    order = np.argsort(f)
    f, K, phi = f[order], K[order], phi[order]
    i = int(np.argmax(phi))
    k_static = float(resp.summary["static_stiffness_N_m"])
    k_oil = float(resp.summary["oil_column_stiffness_N_m"])
    interior = 0 < i < len(f) - 1
    rising = bool(np.all(np.diff(K[i:]) > 0)) if interior else False
    falling = bool(np.all(np.diff(phi[i:]) < 0)) if interior else False
    mean = float(np.sqrt(k_static * k_oil))
    carried = bool(K[-1] > mean)
    criterion = ("the loss angle peaks inside the frequency range (the damper's corner); above it the stiffness "
                 "rises and the loss angle falls at every frequency; the stiffness at the top frequency exceeds "
                 "the geometric mean of the static stiffness and the oil column's A_m^2 J0^2 beta / V_m0 "
                 "(docs/model.md §11)")
    kn = 1e-3
    numbers = [
        ("damper's corner (loss-angle peak)", f"{f[i]:.3g} Hz, loss angle {phi[i]:.1f} deg"),
        (f"stiffness at {f[0]:.3g} Hz / at the corner / at {f[-1]:.3g} Hz",
         f"{K[0] * kn:.1f} / {K[i] * kn:.1f} / {K[-1] * kn:.1f} kN/m"),
        (f"loss angle at {f[-1]:.3g} Hz", f"{phi[-1]:.1f} deg"),
        ("static / oil-column stiffness of the linearised unit (their geometric mean)",
         f"{k_static * kn:.1f} / {k_oil * kn:.0f} kN/m ({mean * kn:.0f} kN/m)"),
        ("above the corner: stiffness rising / loss angle falling at every frequency",
         f"{'yes' if rising else 'no'} / {'yes' if falling else 'no'}"),
    ]
    return StiffeningFinding(interior and rising and falling and carried, float(f[i]), float(phi[i]),
                             float(phi[-1]), float(K[0]), float(K[i]), float(K[-1]), k_static, k_oil, criterion,
                             numbers)


def bode_figure(plt, resp, title: Optional[str] = None, finding: Optional[StiffeningFinding] = None):
    """Dynamic stiffness (log-log) and loss angle against frequency, with the
    static and oil-column limits and the damper's corner."""
    t = resp.tables["response"]
    f = np.asarray(t["frequency_Hz"], dtype=float)
    K = np.asarray(t["stiffness_N_m"], dtype=float)
    phi = np.asarray(t["loss_angle_deg"], dtype=float)
    cracked = np.asarray(t["cracked"]) == "true"
    fig, (a, b) = plt.subplots(2, 1, figsize=(8.5, 8), sharex=True, constrained_layout=True)
    a.loglog(f, K * 1e-3, "o-", color="tab:blue", ms=4, label="|K| = |F1 / W1|")
    a.loglog(f[cracked], K[cracked] * 1e-3, "o", mfc="white", mec="tab:red", ms=7, label="the valve cracks")
    a.axhline(resp.summary["static_stiffness_N_m"] * 1e-3, color="0.4", ls="--", lw=1,
              label="static limit (gas and oil in series)")
    a.axhline(resp.summary["oil_column_stiffness_N_m"] * 1e-3, color="k", ls=":", lw=1.2,
              label="oil column A_m^2 J0^2 beta / V_m0")
    a.set_ylabel("dynamic stiffness |K| (kN/m)")
    b.semilogx(f, phi, "o-", color="tab:green", ms=4)
    b.set_ylabel("loss angle arg(F1 / W1) (deg)")
    b.set_xlabel("frequency (Hz)")
    if finding is not None:
        for ax in (a, b):
            ax.axvline(finding.corner_Hz, color="tab:orange", lw=1, ls="-.")
        b.annotate(f"damper's corner {finding.corner_Hz:.2g} Hz", (finding.corner_Hz, finding.loss_angle_at_corner_deg),
                   xytext=(10, -25), textcoords="offset points", fontsize=9)
    for ax in (a, b):
        ax.grid(alpha=0.3, which="both")
    a.legend(fontsize=8.5, loc="upper left")
    amp = resp.summary.get("amplitude_m", float("nan"))
    fig.suptitle(title or f"Frequency response to a sine of {amp * 1e3:g} mm about SP", fontsize=11)
    return fig


def force_velocity_figure(plt, fv: ForceVelocity, title: Optional[str] = None):
    """Damping force at the peak velocity, jounce and rebound, against the peak velocity."""
    fig, ax = plt.subplots(figsize=(8.5, 6), constrained_layout=True)
    v = fv.peak_velocity_m_s
    ax.plot(v, fv.damping_force_jounce_N * 1e-3, "o-", color="tab:red", label="jounce (moving up)")
    ax.plot(v, -fv.damping_force_rebound_N * 1e-3, "s-", color="tab:blue", label="rebound (moving down), magnitude")
    for x, yj, yr, c in zip(v, fv.damping_force_jounce_N, fv.damping_force_rebound_N, fv.cracked):
        if c:
            ax.plot([x, x], [yj * 1e-3, -yr * 1e-3], "-", color="0.8", lw=6, zorder=0)
    ax.plot([], [], "-", color="0.8", lw=6, label="the valve cracks in the cycle")
    ax.set_xlabel("peak wheel velocity 2 pi f A (m/s)")
    ax.set_ylabel("damping force at mid-stroke, |F_w - static| (kN)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=9)
    fig.suptitle(title or f"Force-velocity characteristic at {fv.frequency_Hz:g} Hz", fontsize=11)
    return fig
