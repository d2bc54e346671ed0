"""Localisation of the gap on the holdout logs: frequency bands, operating regimes, time windows.

* **bands** - base-10 one-third-octave bands (centres ``10**(n/10)`` Hz) over the measured
  range, each holding at least two Welch bins (holdout logs at the first log's sample rate).
  Per channel: the band gap ``sqrt(P_residual / P_measured)`` before and after, the band's
  share of the residual power, and the measured-over-model frequency response from the road
  (and from the force command when the actuator is excited) with the coherence of the
  measurement, so a stiffness or mass error shows up as a shifted resonance and noise as low
  coherence;
* **regimes** - samples classified on the nominal replay of each corner: compression and
  rebound (|strut velocity| above a quarter of its RMS), low relative velocity (below), large
  deflection (beyond twice its RMS), tyre load near zero (below 30 % of static) and actuator
  active (command above 10 % of its peak). Per regime: time fraction, residual RMS over the
  channel's overall RMS, and concentration = share of residual energy / share of time;
* **windows** - 2 s windows (0.5 s hop) ranked by mean normalised residual energy, the worst
  non-overlapping ones reported.
"""

from __future__ import annotations

import numpy as np

from .dataset import LogSet
from .gap import gap_dict
from .replay import Replay

WINDOW = 2.0
"""Window length of the worst-window search [s]."""
WINDOW_HOP = 0.5
"""Hop between candidate windows [s]."""
N_WINDOWS = 5
"""Worst windows reported."""
WELCH_SEGMENT = 8.0
"""Welch segment length [s] (0.125 Hz resolution)."""


def _corner(channel: str, names: tuple[str, ...]) -> str:
    """Suffix of the corner whose strut/tyre a channel belongs to (``""`` for the quarter car)."""
    if "susp_vel" in names:
        return ""
    return "_rear" if channel.endswith("_rear") else "_front"


def _road_index(channel: str, n_road: int) -> int:
    return 1 if n_road > 1 and channel.endswith("_rear") else 0


def third_octave_bands(f_lo: float, f_hi: float) -> list[tuple[float, float, float]]:
    """``(centre, lower edge, upper edge)`` [Hz] of base-10 1/3-octave bands inside [f_lo, f_hi]."""
    out = []
    for n in range(-20, 60):
        fc = 10.0 ** (n / 10.0)
        lo, hi = fc * 10 ** -0.05, fc * 10 ** 0.05
        if lo >= f_lo and hi <= f_hi:
            out.append((fc, lo, hi))
    return out


def bands(hold: LogSet, nominal: Replay, augmented: Replay) -> list[dict]:
    """Per-band gap, residual share and FRF comparison (see module docstring)."""
    from scipy.signal import csd, welch

    fs = 1.0 / hold.logs[0].dt
    # Spectra are averaged over the holdout logs at the first log's sample rate.
    same = [i for i, log in enumerate(hold.logs) if abs(log.dt * fs - 1.0) < 1e-9]
    nper = int(min(min(hold.measured[hold.channels[0]][i].size for i in same), round(WELCH_SEGMENT * fs)))
    has_force = all(hold.logs[i].has_force and np.any(hold.logs[i].force != 0) for i in same)

    def pw(a, b=None):
        return (welch(a, fs, nperseg=nper) if b is None else csd(a, b, fs, nperseg=nper))[1]

    spectra: dict[str, dict[str, np.ndarray]] = {}
    freqs = None
    for c in hold.channels:
        acc: dict[str, np.ndarray] = {}
        ri = _road_index(c, hold.logs[0].road.shape[1])
        for i in same:
            log, s = hold.logs[i], hold.start[i]
            meas = hold.measured[c][i]
            nom = nominal.channel(i, c)[s:]
            aug = augmented.channel(i, c)[s:]
            road = log.road[s:, ri]
            w = meas.size
            parts = {"meas": pw(meas), "res": pw(nom - meas), "res_after": pw(aug - meas), "rr": pw(road),
                     "ry": pw(road, meas), "rm": pw(road, nom)}
            if has_force:
                force = log.force[s:, ri if log.force.shape[1] > 1 else 0]
                parts |= {"ff": pw(force), "fy": pw(force, meas), "fm": pw(force, nom)}
            freqs = welch(meas, fs, nperseg=nper)[0]
            for k, v in parts.items():
                acc[k] = acc.get(k, 0) + w * v
        spectra[c] = acc
    df = freqs[1] - freqs[0]
    out = []
    for fc, lo, hi in third_octave_bands(max(2 * df, 0.5), 0.9 * fs / 2):
        sel = (freqs >= lo) & (freqs < hi)
        if sel.sum() < 2:
            continue
        entry = {"center_hz": fc, "low_hz": lo, "high_hz": hi, "channels": {}}
        for c, sp in spectra.items():
            pm, pr, pa = (float(np.sum(sp[k][sel])) for k in ("meas", "res", "res_after"))
            total = float(np.sum(sp["res"]))
            ch = {"gap": np.sqrt(pr / pm) if pm > 0 else None,
                  "gap_after": np.sqrt(pa / pm) if pm > 0 else None,
                  "residual_share": pr / total if total > 0 else 0.0}
            for name, (xx, xy, xm) in {"road": ("rr", "ry", "rm"), "force": ("ff", "fy", "fm")}.items():
                if xx not in sp:
                    continue
                h_meas, h_model = sp[xy][sel] / sp[xx][sel], sp[xm][sel] / sp[xx][sel]
                ok = np.abs(h_model) > 0
                ratio = h_meas[ok] / h_model[ok]
                coh = np.abs(sp[xy][sel]) ** 2 / (sp[xx][sel] * sp["meas"][sel])
                ch[f"{name}_frf_ratio"] = float(np.median(np.abs(ratio))) if ratio.size else None
                phase = float(np.degrees(np.median(np.angle(ratio)))) if ratio.size else None
                ch[f"{name}_phase_deg"] = phase
                ch[f"{name}_coherence"] = float(np.mean(coh))
            entry["channels"][c] = ch
        out.append(entry)
    return out


def _regime_masks(hold: LogSet, nominal: Replay, i: int, corner: str) -> dict[str, tuple[np.ndarray, str]]:
    s = hold.start[i]
    v = nominal.channel(i, f"susp_vel{corner}")[s:]
    d = nominal.channel(i, f"susp_defl{corner}")[s:]
    load = nominal.channel(i, f"tire_load_ratio{corner}")[s:]
    every = range(len(hold.logs))
    all_v = np.concatenate([nominal.channel(j, f"susp_vel{corner}")[hold.start[j]:] for j in every])
    all_d = np.concatenate([nominal.channel(j, f"susp_defl{corner}")[hold.start[j]:] for j in every])
    v_low = 0.25 * float(np.sqrt(np.mean(all_v ** 2)))
    d_big = 2.0 * float(np.sqrt(np.mean(all_d ** 2)))
    masks = {
        "compression": (v < -v_low, f"strut velocity < -{v_low:.3g} m/s"),
        "rebound": (v > v_low, f"strut velocity > {v_low:.3g} m/s"),
        "low_relative_velocity": (np.abs(v) <= v_low, f"|strut velocity| <= {v_low:.3g} m/s"),
        "large_deflection": (np.abs(d) > d_big, f"|deflection| > {d_big:.3g} m"),
        "tire_load_near_zero": (load < -0.7, "tyre load < 30 % of static"),
    }
    log = hold.logs[i]
    if log.has_force and np.any(log.force != 0):
        f = np.abs(log.force[s:]).max(axis=1)
        masks["actuator_active"] = (f > 0.1 * float(np.abs(log.force).max()), "|force| > 10 % of its peak")
    return masks


def regimes(hold: LogSet, nominal: Replay, augmented: Replay) -> list[dict]:
    """Gap per operating regime (see module docstring)."""
    res_b, res_a = hold.residuals(nominal), hold.residuals(augmented)
    stats: dict[str, dict] = {}
    for c in hold.channels:
        corner = _corner(c, nominal.names)
        total = sum(float(np.sum(r ** 2)) for r in res_b[c])
        for i in range(len(hold.logs)):
            for name, (mask, text) in _regime_masks(hold, nominal, i, corner).items():
                st = stats.setdefault(name, {"definition": text, "n": 0, "count": 0, "ch": {}})
                ch = st["ch"].setdefault(c, [0.0, 0.0, 0])
                ch[0] += float(np.sum(res_b[c][i][mask] ** 2))
                ch[1] += float(np.sum(res_a[c][i][mask] ** 2))
                ch[2] += int(mask.sum())
                st["total_" + c] = total
                if c == hold.channels[0]:
                    st["n"] += mask.size
                    st["count"] += int(mask.sum())
    out = []
    for name, st in stats.items():
        frac = st["count"] / st["n"] if st["n"] else 0.0
        before, after, conc = {}, {}, {}
        for c, (eb, ea, k) in st["ch"].items():
            norm = hold.scale[c] ** 2
            before[c] = float(np.sqrt(eb / k / norm)) if k else 0.0
            after[c] = float(np.sqrt(ea / k / norm)) if k else 0.0
            share = eb / st["total_" + c] if st["total_" + c] > 0 else 0.0
            conc[c] = share / (k / st["n"]) if k else 0.0
        out.append({"regime": name, "definition": st["definition"], "fraction": frac,
                    "gap": gap_dict(before), "gap_after": gap_dict(after),
                    "concentration": float(np.mean(list(conc.values()))), "concentration_channels": conc})
    return out


def windows(hold: LogSet, nominal: Replay, augmented: Replay, n: int = N_WINDOWS,
            length: float = WINDOW) -> list[dict]:
    """The ``n`` worst non-overlapping windows of the nominal replay."""
    res_b, res_a = hold.residuals(nominal), hold.residuals(augmented)
    total = {c: sum(float(np.sum(r ** 2)) for r in res_b[c]) for c in hold.channels}
    found = []
    for i, log in enumerate(hold.logs):
        w, hop = max(2, round(length / log.dt)), max(1, round(WINDOW_HOP / log.dt))
        size = hold.measured[hold.channels[0]][i].size
        if size < w:
            continue
        score = np.zeros((size - w) // hop + 1)
        for c in hold.channels:
            e = np.concatenate([[0.0], np.cumsum(res_b[c][i] ** 2)])
            starts = np.arange(score.size) * hop
            score += (e[starts + w] - e[starts]) / (w * hold.scale[c] ** 2) / len(hold.channels)
        for j, sc in enumerate(score):
            found.append((float(sc), i, j * hop, w))
    found.sort(reverse=True)
    picked: list[tuple[float, int, int, int]] = []
    for sc, i, a, w in found:
        if all(i != pi or a + w <= pa or pa + pw <= a for _, pi, pa, pw in picked):
            picked.append((sc, i, a, w))
        if len(picked) == n:
            break
    out = []
    for _, i, a, w in picked:
        log, s = hold.logs[i], hold.start[i]
        b_ch = {c: float(np.sqrt(np.mean(res_b[c][i][a:a + w] ** 2)) / hold.scale[c]) for c in hold.channels}
        a_ch = {c: float(np.sqrt(np.mean(res_a[c][i][a:a + w] ** 2)) / hold.scale[c]) for c in hold.channels}
        share = np.mean([float(np.sum(res_b[c][i][a:a + w] ** 2)) / total[c]
                         for c in hold.channels if total[c] > 0])
        out.append({"log": log.name, "log_index": i, "start": float(log.time[s + a]),
                    "end": float(log.time[min(s + a + w, log.n_samples - 1)]),
                    "gap": gap_dict(b_ch), "gap_after": gap_dict(a_ch), "share": float(share)})
    return out
