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
    rows = [r for r in table.to_pylist() if not r["error"]]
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
    for name, text in (("certify.md", doc.markdown()), ("certify.html", doc.html())):
        with open(os.path.join(out_dir, name), "w") as f:
            f.write(text)
        written.append(name)
    return written
