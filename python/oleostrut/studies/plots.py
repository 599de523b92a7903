"""The report's figures (matplotlib, Agg). Each function takes outcomes (runner.Outcome) and a
path, and writes one PNG."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..configurations import CONFIG_LABELS, CONFIGS  # noqa: E402

COLORS = {"single": "C0", "double": "C3"}
DPI = 110


def _label(cfg):
    return CONFIG_LABELS.get(cfg, cfg)


def _lam_label(lam):
    return "λ = 2/3" if abs(lam - 2 / 3) < 1e-9 else f"λ = {lam:g}"


def _save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def _lift_fraction_panels(outcomes, height):
    """A row of panels, one per lift fraction: the figure, its axes and (axis, lambda, outcomes)."""
    lams = sorted({o.metrics["lift_fraction"] for o in outcomes})
    fig, axes = plt.subplots(1, len(lams), figsize=(6.2 * len(lams), height), squeeze=False)
    panels = [
        (ax, lam, [o for o in outcomes if o.metrics["lift_fraction"] == lam])
        for ax, lam in zip(axes[0], lams, strict=False)
    ]
    return fig, axes, panels


def landing_load_stroke(outcomes, path):
    """Fig. 4-like: load factor (total and gas force over M_U g) against relative stroke."""
    fig, axes, panels = _lift_fraction_panels(outcomes, 4.8)
    for ax, lam, at_lam in panels:
        for o in at_lam:
            d, p, c = o.data, o.params, COLORS.get(o.case.config, "k")
            w, smax = p["upper.mass"] * p["gravity"], p["strut.stroke_max"]
            k = int(np.argmax(d["strut.stroke"]))
            x = d["strut.stroke"] / smax
            ax.plot(x, d["strut.force"] / w, color=c, lw=0.6, alpha=0.35)
            ax.plot(
                x[: k + 1],
                d["strut.force"][: k + 1] / w,
                color=c,
                lw=2,
                label=f"{_label(o.case.config)}: total, N_pk = {o.metrics['load_factor_peak']:.2f}",
            )
            ax.plot(
                x[: k + 1],
                d["strut.gas_force"][: k + 1] / w,
                color=c,
                lw=1.3,
                ls="--",
                label=f"{_label(o.case.config)}: gas force",
            )
            j = int(np.argmax(d["strut.force"][: k + 1]))
            ax.plot([x[j]], [d["strut.force"][j] / w], "o", color=c, ms=5)
        ax.set_xlim(0, 1.02)
        ax.set_ylim(bottom=0)
        ax.set_xlabel("relative stroke s / s_max")
        ax.set_ylabel("load factor F / (M_U g)")
        ax.set_title(f"Landing at v0 = {p['initial.sink_speed']:g} m/s, {_lam_label(lam)}")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="upper left")
    axes[0][0].annotate(
        "thin: rest of the run (rebound)",
        xy=(0.98, 0.02),
        xycoords="axes fraction",
        ha="right",
        fontsize=8,
        color="0.4",
    )
    _save(fig, path)


def landing_force_stroke(outcomes, path):
    """Strut and gas force (kN) against stroke (mm) over the first compression."""
    fig, _, panels = _lift_fraction_panels(outcomes, 4.5)
    for ax, lam, at_lam in panels:
        for o in at_lam:
            d, c = o.data, COLORS.get(o.case.config, "k")
            k = int(np.argmax(d["strut.stroke"]))
            s = d["strut.stroke"][: k + 1] * 1e3
            for var, symbol, style in (
                ("strut.force", "F_s", {"lw": 2}),
                ("strut.gas_force", "F_g", {"lw": 1.2, "ls": "--"}),
                ("strut.hydraulic_force", "F_h", {"lw": 1, "ls": ":"}),
            ):
                ax.plot(
                    s,
                    d[var][: k + 1] / 1e3,
                    color=c,
                    label=f"{_label(o.case.config)}: {symbol}",
                    **style,
                )
        ax.set_xlabel("stroke s [mm]")
        ax.set_ylabel("force [kN]")
        ax.set_title(f"First compression, {_lam_label(lam)}")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, ncol=2)
    _save(fig, path)


def landing_time(outcomes, path):
    """Time histories of the landings: stroke, strut force, upper-mass acceleration, tyre force."""
    lams = sorted({o.metrics["lift_fraction"] for o in outcomes})
    rows = [
        ("strut.stroke", 1e3, "stroke [mm]"),
        ("strut.force", 1e-3, "strut force [kN]"),
        ("upper.acceleration", 1.0, "upper-mass accel. [m/s²]"),
        ("tire.force", 1e-3, "tyre force [kN]"),
    ]
    fig, axes = plt.subplots(
        len(rows), len(lams), figsize=(6.2 * len(lams), 9), sharex=True, squeeze=False
    )
    for j, lam in enumerate(lams):
        for o in outcomes:
            if o.metrics["lift_fraction"] != lam:
                continue
            d, c = o.data, COLORS.get(o.case.config, "k")
            for i, (name, scale, _) in enumerate(rows):
                axes[i][j].plot(
                    d["time"], d[name] * scale, color=c, lw=1.3, label=_label(o.case.config)
                )
            axes[0][j].axvline(o.metrics["t_pk"], color=c, lw=0.8, ls=":")
        axes[0][j].set_title(f"Landing, {_lam_label(lam)} (dotted: t_pk)")
        for i, (_, _, lab) in enumerate(rows):
            axes[i][j].set_ylabel(lab)
            axes[i][j].grid(True, alpha=0.3)
        axes[-1][j].set_xlabel("time [s]")
        axes[0][j].legend(fontsize=8)
    _save(fig, path)


def bump_loops(outcomes, path):
    """Fig. 6-like load-stroke loops of the bumps: the paved one zoomed (load-factor increment
    against the stroke from static), the larger ones as load factor against relative stroke."""
    surfaces = list(dict.fromkeys(o.metrics["surface"] for o in outcomes))
    fig, axes = plt.subplots(1, len(surfaces), figsize=(5.2 * len(surfaces), 4.6), squeeze=False)
    for ax, surf in zip(axes[0], surfaces, strict=False):
        group = [o for o in outcomes if o.metrics["surface"] == surf]
        tiny = all(o.metrics["height"] < 0.005 for o in group)
        for o in group:
            d, p, c = o.data, o.params, COLORS.get(o.case.config, "k")
            w, smax = p["upper.mass"] * p["gravity"], p["strut.stroke_max"]
            lab = f"{_label(o.case.config)}: ΔN_max = {o.metrics['delta_n_max']:.4f}"
            if tiny:
                ax.plot(
                    (d["strut.stroke"] - d["strut.stroke"][0]) * 1e3,
                    d["strut.force"] / w - 1.0,
                    color=c,
                    lw=2.5 if o.case.config == "single" else 1.2,
                    ls="-" if o.case.config == "single" else "--",
                    label=lab,
                )
            else:
                ax.plot(d["strut.stroke"] / smax, d["strut.force"] / w, color=c, lw=1.3, label=lab)
                ax.plot(
                    [d["strut.stroke"][0] / smax],
                    [d["strut.force"][0] / w],
                    "o",
                    color=c,
                    ms=7,
                    mec="k",
                    zorder=5,
                )
        h = group[0].metrics["height"]
        ax.set_title(f"{surf} bump, H = {h * 1e3:g} mm, V = 3 m/s")
        if tiny:
            ax.set_xlabel("stroke from static s − s_s [mm]")
            ax.set_ylabel("load-factor increment ΔN")
        else:
            ax.set_xlim(0, 1.02)
            ax.set_xlabel("relative stroke s / s_max (dot: static)")
            ax.set_ylabel("load factor F_s / (M_U g)")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="upper left")
    _save(fig, path)


def bump_time(outcomes, path):
    """Time histories of the bumps: load-factor increment, stroke, tyre force."""
    surfaces = list(dict.fromkeys(o.metrics["surface"] for o in outcomes))
    fig, axes = plt.subplots(
        3, len(surfaces), figsize=(5.2 * len(surfaces), 8), sharex=True, squeeze=False
    )
    for j, surf in enumerate(surfaces):
        for o in outcomes:
            if o.metrics["surface"] != surf:
                continue
            d, p, c = o.data, o.params, COLORS.get(o.case.config, "k")
            w = p["upper.mass"] * p["gravity"]
            lw = 2.5 if o.case.config == "single" else 1.2
            ls = "-" if o.case.config == "single" else "--"
            axes[0][j].plot(
                d["time"],
                d["strut.force"] / w - 1.0,
                color=c,
                lw=lw,
                ls=ls,
                label=_label(o.case.config),
            )
            axes[1][j].plot(d["time"], d["strut.stroke"] * 1e3, color=c, lw=lw, ls=ls)
            axes[2][j].plot(d["time"], d["tire.force"] / 1e3, color=c, lw=lw, ls=ls)
        axes[0][j].set_title(f"{surf} bump")
        axes[0][j].set_ylabel("ΔN = F_s/(M_U g) − 1")
        axes[1][j].set_ylabel("stroke [mm]")
        axes[2][j].set_ylabel("tyre force [kN] (0 = lift-off)")
        axes[2][j].set_xlabel("time [s]")
        for i in range(3):
            axes[i][j].grid(True, alpha=0.3)
        axes[0][j].legend(fontsize=8)
    _save(fig, path)


def _config_order(cfg):
    order = list(CONFIGS)
    return order.index(cfg) if cfg in order else len(order)


def transmissibility(outcomes, path, heave_frequency=None, settle_limit=0.01, period2_limit=0.02):
    """Fig. 7-like: T(f) for both amplitudes and configurations (log-log)."""
    fig, ax = plt.subplots(figsize=(8, 5.5))
    keys = sorted(
        {(o.case.config, o.metrics["amplitude"]) for o in outcomes},
        key=lambda k: (_config_order(k[0]), k[1]),
    )
    for cfg, z in keys:
        rows = sorted(
            (o.metrics for o in outcomes if o.case.config == cfg and o.metrics["amplitude"] == z),
            key=lambda m: m["frequency"],
        )
        f = np.array([m["frequency"] for m in rows])
        t = np.array([m["T"] for m in rows])
        big = z >= max(k[1] for k in keys)
        ax.plot(
            f,
            t,
            color=COLORS.get(cfg, "k"),
            ls="-" if big else "--",
            marker="s" if big else "o",
            ms=4,
            lw=1.5,
            label=f"{_label(cfg)}, Z = {z * 1e3:g} mm",
        )
        bad = np.array([abs(m["settling_change"]) > settle_limit for m in rows])
        if bad.any():
            ax.plot(f[bad], t[bad], "kx", ms=9, mew=1.5)
        p2 = np.array([m.get("period_ptp_spread", 0.0) > period2_limit for m in rows])
        if p2.any():
            ax.plot(f[p2], t[p2], "o", mfc="none", mec="k", ms=10, mew=1.0)
    if any(abs(o.metrics["settling_change"]) > settle_limit for o in outcomes):
        ax.plot([], [], "kx", label=f"not settled (|ΔT| > {settle_limit:.0%} over 5 periods)")
    if any(o.metrics.get("period_ptp_spread", 0.0) > period2_limit for o in outcomes):
        ax.plot(
            [], [], "o", mfc="none", mec="k", ms=10, label="not periodic at the forcing period (†)"
        )
    if heave_frequency:
        ax.axvline(heave_frequency, color="0.5", lw=0.8, ls=":")
        ax.text(
            heave_frequency,
            0.5,
            f" linear heave {heave_frequency:.2f} Hz ",
            rotation=90,
            fontsize=8,
            color="0.4",
            ha="right",
            va="center",
            transform=ax.get_xaxis_transform(),
        )
    ax.axhline(1.0, color="0.6", lw=0.6)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("frequency f [Hz]")
    ax.set_ylabel("transmissibility T = (max y_U − min y_U) / (2Z)")
    ax.set_title("Stepped-sine transmissibility, road to upper mass")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=9, loc="lower left")
    _save(fig, path)


def sine_stroke(outcomes, path, static_strokes=None):
    """Jacking: mean stroke and stroke range over the evaluation window against frequency."""
    keys = sorted(
        {(o.case.config, o.metrics["amplitude"]) for o in outcomes},
        key=lambda k: (_config_order(k[0]), k[1]),
    )
    fig, ax = plt.subplots(figsize=(8, 5))
    for cfg, z in keys:
        rows = sorted(
            (o.metrics for o in outcomes if o.case.config == cfg and o.metrics["amplitude"] == z),
            key=lambda m: m["frequency"],
        )
        f = np.array([m["frequency"] for m in rows])
        big = z >= max(k[1] for k in keys)
        c = COLORS.get(cfg, "k")
        ax.plot(
            f,
            [m["stroke_mean"] * 1e3 for m in rows],
            color=c,
            ls="-" if big else "--",
            marker="s" if big else "o",
            ms=3,
            label=f"{_label(cfg)}, Z = {z * 1e3:g} mm: mean",
        )
        ax.fill_between(
            f,
            [m["stroke_min"] * 1e3 for m in rows],
            [m["stroke_max"] * 1e3 for m in rows],
            color=c,
            alpha=0.10 if big else 0.18,
        )
    for cfg, s in (static_strokes or {}).items():
        ax.axhline(s * 1e3, color=COLORS.get(cfg, "k"), lw=0.7, ls=":")
    ax.set_xscale("log")
    ax.set_xlabel("frequency f [Hz]")
    ax.set_ylabel("stroke over the evaluation window [mm]")
    ax.set_title("Jacking: mean stroke (lines) and range (bands); dotted: static stroke")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, ncol=2)
    _save(fig, path)


def sine_example(outcomes, path):
    """Upper-mass motion and road over the settling-check and evaluation windows, one run per
    configuration (its transmissibility peak at the largest amplitude)."""
    fig, axes = plt.subplots(len(outcomes), 1, figsize=(9, 3.0 * len(outcomes)), squeeze=False)
    for ax, o in zip(axes[:, 0], outcomes, strict=False):
        d, m = o.data, o.metrics
        f, n = m["frequency"], m["settling_periods"]
        z, _, _ = o.case.road.profile(d["time"])
        y0 = float(np.mean(d["upper.position"]))
        ax.plot(
            d["time"],
            (d["upper.position"] - y0) * 1e3,
            color=COLORS.get(o.case.config, "k"),
            lw=1.3,
            label="upper mass y_U − mean",
        )
        ax.plot(d["time"], z * 1e3, color="0.5", lw=0.8, label="road z_r")
        ax.axvspan((n - 5) / f, n / f, color="0.85", alpha=0.5)
        ax.axvspan(n / f, (n + 5) / f, color="C2", alpha=0.12)
        ax.set_title(
            f"{_label(o.case.config)}, Z = {m['amplitude'] * 1e3:g} mm, f = {f:g} Hz: "
            f"T = {m['T']:.3f} (grey: settling check, {m['T_previous']:.3f}; green: evaluation)",
            fontsize=9,
        )
        ax.set_ylabel("[mm]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    axes[-1, 0].set_xlabel("time [s]")
    _save(fig, path)


def checks_oscillation(outcomes, path, closed):
    """The free heave oscillation of the checks, with the closed-form period marked."""
    fig, ax = plt.subplots(figsize=(8, 3.6))
    for o in outcomes:
        d = o.data
        ax.plot(
            d["time"],
            (d["upper.position"] - d["upper.position"].mean()) * 1e3,
            color=COLORS.get(o.case.config, "k"),
            lw=2.2 if o.case.config == "single" else 1.0,
            ls="-" if o.case.config == "single" else "--",
            label=f"{_label(o.case.config)}: {o.metrics['heave_frequency']:.4f} Hz",
        )
    if closed:
        per = 1.0 / closed
        for k in range(int(6 / per) + 1):
            ax.axvline(k * per, color="0.6", lw=0.5, ls=":")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("y_U − mean [mm]")
    ax.set_title(
        "Free heave oscillation about the static point (friction off); dotted: closed-form period",
        fontsize=9,
    )
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    _save(fig, path)
