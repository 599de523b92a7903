"""The paper's four conclusions, evaluated with the numbers of a run (the results dictionary that
report.py writes as metrics.json)."""

from __future__ import annotations

HOLDS, PARTLY, FAILS, NOT_EVALUATED = "holds", "partly holds", "does not hold", "not evaluated"

# Relative difference below which two figures count as identical (paved bump).
IDENTICAL = 0.01


# What the paper concludes, by conclusion id.
CLAIMS = {
    "landing": "The double-stage strut is better for landing: lower peak load factor "
    "and higher absorber efficiency.",
    "paved": "On a paved runway bump the two struts respond identically.",
    "large_bumps": "On large (semi-prepared, unprepared) bumps the double-stage strut "
    "gives the lower load-factor increment.",
    "transmissibility": "At large excitation amplitude the double-stage strut has the "
    "lower transmissibility.",
}


def _claim(cid):
    return {"id": cid, "paper": CLAIMS[cid]}


def _not_evaluated(c, needs):
    return dict(
        c, verdict=NOT_EVALUATED, detail=f"needs the {needs} of both configurations", numbers={}
    )


def _by(rows, **keys):
    return [r for r in rows if all(r.get(k) == v for k, v in keys.items())]


def _one(rows, **keys):
    found = _by(rows, **keys)
    return found[0] if found else None


def _lamtext(lam):
    return "2/3" if abs(lam - 2 / 3) < 1e-9 else f"{lam:g}"


def landing(results) -> dict:
    c = _claim("landing")
    rows = results.get("landing", [])
    lams = sorted({r["lift_fraction"] for r in rows})
    pairs = [
        (
            lam,
            _one(rows, config="single", lift_fraction=lam),
            _one(rows, config="double", lift_fraction=lam),
        )
        for lam in lams
    ]
    pairs = [(lam, s, d) for lam, s, d in pairs if s and d]
    if not pairs:
        return _not_evaluated(c, "landing study")
    lower_n = [d["load_factor_peak"] < s["load_factor_peak"] for _, s, d in pairs]
    higher_eta = [d["efficiency"] > s["efficiency"] for _, s, d in pairs]
    parts, numbers = [], {}
    for lam, s, d in pairs:
        lab = _lamtext(lam)
        dn = d["load_factor_peak"] / s["load_factor_peak"] - 1.0
        de = d["efficiency"] - s["efficiency"]
        ds = d["stroke_peak"] / s["stroke_peak"] - 1.0
        numbers[f"lambda={lam:.3f}"] = {
            "N_pk_single": s["load_factor_peak"],
            "N_pk_double": d["load_factor_peak"],
            "N_pk_change": dn,
            "eta_single": s["efficiency"],
            "eta_double": d["efficiency"],
            "eta_change": de,
            "s_pk_single": s["stroke_peak"],
            "s_pk_double": d["stroke_peak"],
            "s_pk_change": ds,
        }
        parts.append(
            f"λ = {lab}: N_pk {s['load_factor_peak']:.3f} (single) vs {d['load_factor_peak']:.3f} "
            f"(double), {dn:+.1%}; η {s['efficiency']:.3f} vs {d['efficiency']:.3f}, {de:+.3f}; "
            f"s_pk {s['stroke_peak'] * 1e3:.1f} vs {d['stroke_peak'] * 1e3:.1f} mm, {ds:+.1%}"
        )
    if all(lower_n) and all(higher_eta):
        verdict = HOLDS
        why = "The double stage has the lower peak load factor and the higher efficiency."
    elif all(higher_eta) and not any(lower_n):
        verdict = PARTLY
        lam, s, d = pairs[0]
        why = (
            "Only the efficiency claim holds: the double stage's peak load factor is higher. Its "
            "charge "
            "(same static pressure and volume, but at 70 mm instead of 220 mm of stroke) gives the "
            "higher "
            "gas force at every stroke, so it stops the mass in a shorter stroke; since "
            "F_pk = W / (η s_pk) with W the work absorbed over the first compression, the higher η "
            "does "
            f"not make up for it (λ = {_lamtext(lam)}: W {s['absorbed_energy'] / 1e3:.2f} vs "
            f"{d['absorbed_energy'] / 1e3:.2f} kJ, η s_pk "
            f"{s['efficiency'] * s['stroke_peak'] * 1e3:.1f} vs "
            f"{d['efficiency'] * d['stroke_peak'] * 1e3:.1f} mm). The double stage keeps more "
            "stroke in "
            "reserve."
        )
    elif any(lower_n) or any(higher_eta):
        verdict = PARTLY
        why = "Mixed: see the numbers per lift fraction."
    else:
        verdict = FAILS
        why = "The double stage has the higher peak load factor and the lower efficiency."
    return dict(c, verdict=verdict, detail=why + " " + "; ".join(parts) + ".", numbers=numbers)


def _bump_pair(results, surface):
    rows = results.get("bump", [])
    return _one(rows, config="single", surface=surface), _one(
        rows, config="double", surface=surface
    )


def paved(results) -> dict:
    c = _claim("paved")
    s, d = _bump_pair(results, "paved")
    if not (s and d):
        return _not_evaluated(c, "paved bump")
    rel = abs(d["delta_n_max"] - s["delta_n_max"]) / abs(s["delta_n_max"])
    rel_range = abs(d["stroke_range"] - s["stroke_range"]) / s["stroke_range"]
    verdict = HOLDS if rel < IDENTICAL and rel_range < IDENTICAL else FAILS
    detail = (
        f"ΔN_max {s['delta_n_max']:.6f} (single) vs {d['delta_n_max']:.6f} (double), relative "
        f"difference {rel:.1e}; stroke range {s['stroke_range'] * 1e3:.4f} vs "
        f"{d['stroke_range'] * 1e3:.4f} mm. Below break-over both gas springs follow the same "
        f"polytropic law from the same static pressure and volume, so the small-motion dynamics "
        f"are the same; the double stage stays on its primary stage "
        f"({'opens' if d['secondary_opened'] else 'does not open'} the secondary chamber)."
    )
    return dict(
        c,
        verdict=verdict,
        detail=detail,
        numbers={
            "delta_n_single": s["delta_n_max"],
            "delta_n_double": d["delta_n_max"],
            "relative_difference": rel,
            "stroke_range_relative_difference": rel_range,
        },
    )


def large_bumps(results) -> dict:
    c = _claim("large_bumps")
    rows = results.get("bump", [])
    surfaces = [s for s in dict.fromkeys(r["surface"] for r in rows) if s != "paved"]
    pairs = [(surf, *_bump_pair(results, surf)) for surf in surfaces]
    pairs = [(surf, s, d) for surf, s, d in pairs if s and d]
    if not pairs:
        return _not_evaluated(c, "large bumps")
    parts, numbers = [], {}
    for surf, s, d in pairs:
        ch = d["delta_n_max"] / s["delta_n_max"] - 1.0
        numbers[surf] = {
            "delta_n_single": s["delta_n_max"],
            "delta_n_double": d["delta_n_max"],
            "change": ch,
        }
        parts.append(
            f"{surf} (H = {s['height'] * 1e3:g} mm): ΔN_max {s['delta_n_max']:.3f} vs "
            f"{d['delta_n_max']:.3f}, {ch:+.1%}"
        )
    better = [d["delta_n_max"] < s["delta_n_max"] for _, s, d in pairs]
    verdict = HOLDS if all(better) else (PARTLY if any(better) else FAILS)
    return dict(c, verdict=verdict, detail="; ".join(parts) + ".", numbers=numbers)


def transmissibility(results) -> dict:
    c = _claim("transmissibility")
    peaks = results.get("sine_peaks", [])
    amps = sorted({p["amplitude"] for p in peaks})
    if not amps:
        return _not_evaluated(c, "sine study")
    numbers, parts = {}, []
    for z in amps:
        s, d = _one(peaks, config="single", amplitude=z), _one(peaks, config="double", amplitude=z)
        if s and d:
            ch = d["T_peak"] / s["T_peak"] - 1.0
            numbers[f"Z={z:g}"] = {
                "T_peak_single": s["T_peak"],
                "f_peak_single": s["f_peak"],
                "T_peak_double": d["T_peak"],
                "f_peak_double": d["f_peak"],
                "change": ch,
            }
            parts.append(
                f"Z = {z * 1e3:g} mm: peak T {s['T_peak']:.3f} at {s['f_peak']:g} Hz (single) vs "
                f"{d['T_peak']:.3f} at {d['f_peak']:g} Hz (double), {ch:+.1%}"
            )
    big = f"Z={amps[-1]:g}"
    if big not in numbers:
        return _not_evaluated(c, "sine study")
    # Where on the grid (at the large amplitude) the double stage is not the lower one.
    rows = results.get("sine", [])
    worse = []
    for r in _by(rows, config="double", amplitude=amps[-1]):
        s = _one(rows, config="single", amplitude=amps[-1], frequency=r["frequency"])
        if s and r["T"] > s["T"] * (1 + 1e-6):
            worse.append((r["frequency"], r["T"] / s["T"] - 1.0))
    worse.sort()
    numbers[big]["frequencies_double_higher"] = [f for f, _ in worse]
    verdict = HOLDS if numbers[big]["T_peak_double"] < numbers[big]["T_peak_single"] else FAILS
    tail = ""
    if worse:
        tail = (
            f" Off resonance the double stage is not lower everywhere: at Z = {amps[-1] * 1e3:g} "
            "mm its T "
            f"is higher at " + ", ".join(f"{f:g} Hz ({x:+.1%})" for f, x in worse) + "."
        )
    return dict(c, verdict=verdict, detail="; ".join(parts) + "." + tail, numbers=numbers)


def evaluate(results) -> list:
    return [landing(results), paved(results), large_bumps(results), transmissibility(results)]
