"""Tables (Parquet, CSV) and reports (Markdown, HTML with the plots embedded) of the workbench.
The document model is the studies' (``studies.report.Doc``)."""

from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pyarrow as pa  # noqa: E402
import pyarrow.csv as pacsv  # noqa: E402
import pyarrow.parquet as pq  # noqa: E402

from ..studies.report import Doc  # noqa: E402


def write_tables(table: pa.Table, out_dir: str, name: str) -> list[str]:
    """``name.parquet`` and ``name.csv`` (SI units, temperatures in degC)."""
    os.makedirs(out_dir, exist_ok=True)
    pq.write_table(table, os.path.join(out_dir, name + ".parquet"))
    pacsv.write_csv(table, os.path.join(out_dir, name + ".csv"))
    return [name + ".parquet", name + ".csv"]


def _group(rows, *keys):
    out: dict = {}
    for r in rows:
        out.setdefault(tuple(r[k] for k in keys), []).append(r)
    return out


def envelope_plots(rows, out_dir: str) -> list[tuple[str, str]]:
    """Load factor and stroke margins against sink speed and against temperature, per weight."""
    weights = sorted({r["weight"] for r in rows})
    lifts = sorted({r["lift"] for r in rows})
    temps = sorted({r["temperature"] for r in rows})
    speeds = sorted({r["sink_speed"] for r in rows})
    cmap = plt.get_cmap("coolwarm")
    figs = []

    def panels(xkey, xs, series_key, series, xlabel, fname, caption, colour):
        fig, axes = plt.subplots(
            3, len(weights), figsize=(3.4 * len(weights) + 1, 8.4), squeeze=False, sharex=True
        )
        for j, w in enumerate(weights):
            for i, (ykey, ylabel) in enumerate(
                [
                    ("n_725", "limit load factor n (29.725(e))"),
                    ("stroke_margin", "limit-drop stroke margin [mm]"),
                    ("reserve_stroke_margin", "reserve-drop stroke margin [mm]"),
                ]
            ):
                ax = axes[i][j]
                for lam in lifts:
                    for k, sv in enumerate(series):
                        pts = sorted(
                            (r[xkey], r[ykey])
                            for r in rows
                            if r["weight"] == w and r["lift"] == lam and r[series_key] == sv
                        )
                        if not pts:
                            continue
                        x, y = zip(*pts, strict=True)
                        scale = 1e3 if "margin" in ykey else 1.0
                        ax.plot(
                            x,
                            [v * scale for v in y],
                            "o-" if lam == lifts[-1] else "s--",
                            ms=3,
                            color=colour(k, len(series)),
                            label=f"{series_key[:4]} {sv:g}, λ {lam:.2f}",
                        )
                if ykey == "n_725":
                    ax.axhline(rows[0]["load_factor_limit"], color="k", lw=0.8, ls=":")
                else:
                    ax.axhline(0.0, color="k", lw=0.8, ls=":")
                if j == 0:
                    ax.set_ylabel(ylabel, fontsize=8)
                if i == 0:
                    ax.set_title(f"weight {w:g} kg", fontsize=9)
                if i == 2:
                    ax.set_xlabel(xlabel)
                ax.grid(alpha=0.3)
        axes[0][-1].legend(fontsize=6, loc="best")
        fig.tight_layout()
        path = os.path.join(out_dir, fname)
        fig.savefig(path, dpi=110)
        plt.close(fig)
        figs.append((path, caption))

    def by_temp(k, n):
        return cmap(k / max(n - 1, 1))

    def by_speed(k, n):
        return plt.get_cmap("viridis")(k / max(n - 1, 1))

    panels(
        "sink_speed",
        speeds,
        "temperature",
        temps,
        "limit sink speed [m/s]",
        "envelope_sink_speed.png",
        "Limit load factor n_725 and stroke margins against sink speed, per weight; colour: gas "
        "temperature (blue cold, red hot); dotted: the criteria",
        by_temp,
    )
    panels(
        "temperature",
        temps,
        "sink_speed",
        speeds,
        "gas temperature [°C]",
        "envelope_temperature.png",
        "The same against gas temperature; colour: sink speed",
        by_speed,
    )
    return figs


def write_certification(table: pa.Table, matrix, out_dir: str, with_report=True) -> list[str]:
    written = write_tables(table, out_dir, "certify")
    if not with_report:
        return written
    every = [r for r in table.to_pylist() if not r["error"]]
    rows = [r for r in every if r["kind"] == "drop"]
    airframe_rows = [r for r in every if r["kind"] == "airframe"]
    doc = Doc(matrix.title)
    n_pass = sum(r["passed"] for r in rows)
    worst_n = max(rows, key=lambda r: r["n_725"])
    worst_s = min(rows, key=lambda r: r["reserve_stroke_margin"])
    c = matrix.criteria
    doc.p(
        f"{len(rows)} cases from `{os.path.basename(matrix.source)}`: **{n_pass} pass** 29.725 "
        f"(n_725 ≤ {c.limit_load_factor:g}, limit-drop stroke margin ≥ "
        f"{c.limit_stroke_margin * 1e3:g} mm) and 29.727 (reserve-drop stroke margin ≥ "
        f"{c.reserve_stroke_margin * 1e3:g} mm, i.e. no bottoming)."
    )
    doc.ul(
        [
            f"highest limit load factor n_725 = {worst_n['n_725']:.3f} (n_direct "
            f"{worst_n['n_direct']:.3f}) at {worst_n['weight']:g} kg, "
            f"{worst_n['sink_speed']:.3f} m/s, λ {worst_n['lift']:.3f}, "
            f"{worst_n['temperature']:g} °C",
            f"smallest reserve-drop stroke margin {worst_s['reserve_stroke_margin'] * 1e3:.1f} mm "
            f"at {worst_s['weight']:g} kg, {worst_s['sink_speed']:.3f} m/s "
            f"(reserve {worst_s['reserve_drop_height']:.3f} m, λ {worst_s['reserve_lift']:.3f}), "
            f"{worst_s['temperature']:g} °C",
            "n_725 / n_direct over the matrix: "
            f"{min(r['n_ratio'] for r in rows):.4f} to {max(r['n_ratio'] for r in rows):.4f}",
        ]
    )
    doc.h(2, "Method")
    doc.p(
        "Limit drop (29.725): sink speed v₀ = √(2gh). The lift is applied directly (the FMU's "
        "`lift_fraction`), giving n_direct = F_pk/(Wg) + λ, and as the effective mass "
        "W_e = W (h + (1 − λ) d)/(h + d) of 29.725(d) dropped without lift, giving "
        "n_725 = n_j W_e/W + λ with n_j = a_pk/g + 1 (29.725(e)); d is the drop mass's travel "
        "after contact, found by iteration. Both drops put the same energy W g (h + (1 − λ) d) "
        "into the gear; the lighter effective mass is decelerated harder, so n_725 differs from "
        "n_direct. Reserve drop (29.727): 1.5 h and 1.5 λ (at most 1), lift applied directly; "
        "pass = no bottoming (stroke margin). The gas charge is serviced at "
        f"{rows[0]['servicing_temperature']:g} °C and follows p ∝ T at its full-extension volume "
        "(docs/oleostrut.md §17). Steps: 1 ms, the figures of the first compression "
        "(docs/oleostrut.md §8.2)."
    )
    doc.h(2, "Envelope")
    for path, caption in envelope_plots(rows, out_dir):
        doc.img(path, caption)
        written.append(os.path.basename(path))
    doc.h(2, "Cases")
    header = [
        "W kg",
        "v₀ m/s",
        "λ",
        "T °C",
        "F_s kN",
        "F_t kN",
        "n_direct",
        "n_725",
        "W_e kg",
        "s_pk mm",
        "margin mm",
        "η",
        "reserve margin mm",
        "pass",
    ]
    body = [
        [
            f"{r['weight']:g}",
            f"{r['sink_speed']:.3f}",
            f"{r['lift']:.3f}",
            f"{r['temperature']:g}",
            f"{r['strut_force_peak'] / 1e3:.1f}",
            f"{r['tire_force_peak'] / 1e3:.1f}",
            f"{r['n_direct']:.3f}",
            f"{r['n_725']:.3f}",
            f"{r['effective_mass']:.0f}",
            f"{r['stroke_peak'] * 1e3:.1f}",
            f"{r['stroke_margin'] * 1e3:.1f}",
            f"{r['efficiency']:.3f}",
            f"{r['reserve_stroke_margin'] * 1e3:.1f}",
            "pass" if r["passed"] else "**FAIL**",
        ]
        for r in rows
    ]
    doc.table(header, body)
    if airframe_rows:
        doc.h(2, "Airframe cases (3 gears, FMPy master)")
        doc.p(
            "The SSP packages of `oleostrut ssp` (docs/airframe.md), Gauss-Seidel with input "
            "derivatives at 1 ms, with the case's sink speed, lift and gas temperature."
        )
        gears = ("nose", "left", "right")
        doc.table(
            ["scenario", "v₀ m/s", "λ", "T °C", "n_pk"]
            + [f"{g} F_s kN" for g in gears]
            + [f"{g} margin mm" for g in gears],
            [
                [r["scenario"], f"{r['sink_speed']:.3f}", f"{r['lift']:.3f}",
                 f"{r['temperature']:g}", f"{r['load_factor_peak']:.3f}"]
                + [f"{r[g + '.strut_force_peak'] / 1e3:.1f}" for g in gears]
                + [f"{r[g + '.stroke_margin'] * 1e3:.1f}" for g in gears]
                for r in airframe_rows
            ],
        )  # fmt: skip
    for name, text in (("certify.md", doc.markdown()), ("certify.html", doc.html())):
        with open(os.path.join(out_dir, name), "w") as f:
            f.write(text)
        written.append(name)
    return written


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_jsonable(v) for v in x]
    if isinstance(x, float) and x != x:
        return None
    return x


def write_optimisation(results: dict, problems: dict, settings: dict, out_dir: str) -> list[str]:
    """optimise.json, optimise.csv/.parquet (one row per design), optimise.md/.html."""
    import json

    from .optimise import answer

    os.makedirs(out_dir, exist_ok=True)
    written = []
    with open(os.path.join(out_dir, "optimise.json"), "w") as f:
        json.dump(_jsonable({"settings": settings, "results": results}), f, indent=1)
    written.append("optimise.json")
    labels = {
        "default single": results["default"]["single"],
        "default double": results["default"]["double"],
        "optimised single": results["single"],
        "optimised double": results["double"],
        "double, dN ≤ single's": results["double-vs-single"],
    }
    for cfg, front in results.get("pareto", {}).items():
        for r in front:
            labels[f"{cfg}, dN ≤ {r['epsilon']:.3f}"] = r
    rows = []
    for label, r in labels.items():
        row = {"design": label}
        for k in (
            "n_725",
            "n_direct",
            "bump_delta_n",
            "heave_frequency",
            "static_stroke",
            "reserve_stroke_margin",
            "stroke_peak",
            "efficiency",
            "feasible",
        ):
            row[k] = r.get(k)
        row.update({k: float(v) for k, v in r["design"].items()})
        rows.append(row)
    written += write_tables(pa.Table.from_pylist(rows), out_dir, "optimise")
    p = problems["double"]
    doc = Doc("Charge and orifice optimisation: single vs double stage")
    ans = answer(results)
    doc.p(("**Yes.** " if ans["both"] else "**No.** ") + ans["text"])
    doc.h(2, "Problem")
    doc.ul(
        [
            f"objective: n_725 of the 29.725 limit drop at {p.weight:g} kg, {p.sink_speed:g} m/s, "
            f"lift {p.lift:.3f} (effective-mass formula, docs/oleostrut.md §17)",
            f"heave frequency (K_s in series with the tyre) in [{p.heave_band[0]:g}, "
            f"{p.heave_band[1]:g}] Hz; static stroke in [{p.static_stroke_band[0] * 1e3:g}, "
            f"{p.static_stroke_band[1] * 1e3:g}] mm",
            f"29.727 reserve drop (1.5 h, lift {min(1.5 * p.lift, 1):.3f}) stroke margin ≥ "
            f"{p.reserve_margin * 1e3:g} mm; no bottoming in the limit drop",
            "semi-prepared bump (53.2 mm at 3 m/s) ΔN evaluated for every design"
            + (f", at most {p.bump_limit:g}" if p.bump_limit is not None else ""),
            "variables and bounds: "
            + "; ".join(f"{n} [{lo:g}, {hi:g}]" for n, (lo, hi) in problems["double"].bounds)
            + " (single stage: no secondary chamber). Compression orifice area = 4 π d_o²/4 via "
            "`orifice.diameter`; rebound area = N_e π d_o²/4 via the integer "
            "`orifice.count_extension`",
            f"SciPy differential_evolution, popsize {settings['popsize']}, "
            f"{settings['maxiter']} generations, seed {settings['seed']}, penalties for "
            "violated constraints; each generation is one set of Dask tasks",
        ]
    )
    doc.h(2, "Designs")
    header = [
        "design",
        "n_725",
        "bump ΔN",
        "f_heave Hz",
        "s_static mm",
        "reserve margin mm",
        "η",
        "p10 MPa",
        "V10 L",
        "p20 MPa",
        "V20 L",
        "d_o mm",
        "N_e",
        "feasible",
    ]

    def fmt(v, scale=1.0, spec=".3f"):
        return "–" if v is None or v != v else format(v * scale, spec)

    body = []
    for r in rows:
        body.append(
            [
                r["design"],
                fmt(r["n_725"]),
                fmt(r["bump_delta_n"]),
                fmt(r["heave_frequency"]),
                fmt(r["static_stroke"], 1e3, ".1f"),
                fmt(r["reserve_stroke_margin"], 1e3, ".1f"),
                fmt(r["efficiency"]),
                fmt(r.get("gas.primary.pressure"), 1e-6),
                fmt(r.get("gas.primary.volume"), 1e3),
                fmt(
                    r.get("gas.secondary.pressure") if r.get("gas.secondary.volume") else None, 1e-6
                ),
                fmt(r.get("gas.secondary.volume"), 1e3),
                fmt(r.get("orifice.diameter"), 1e3, ".2f"),
                fmt(r.get("orifice.count_extension"), 1.0, ".0f"),
                "yes" if r["feasible"] else "**no**",
            ]
        )
    doc.table(header, body)
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for label, r in zip(labels, rows, strict=True):
        if r["n_725"] is None:
            continue
        marker = "o" if "single" in label else "s"
        ax.plot(r["bump_delta_n"], r["n_725"], marker, label=label)
    ax.set_xlabel("semi-prepared bump ΔN")
    ax.set_ylabel("limit-drop load factor n_725")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    path = os.path.join(out_dir, "optimise_front.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    doc.img(path, "Landing load factor against bump response of every design in the table")
    written.append("optimise_front.png")
    for name, text in (("optimise.md", doc.markdown()), ("optimise.html", doc.html())):
        with open(os.path.join(out_dir, name), "w") as f:
            f.write(text)
        written.append(name)
    return written
