#!/usr/bin/env python3
"""Simulate the default landing of OleoStrut.fmu through FMPy (MODEL.md §8.2) and report it.

Prints the peak strut force, stroke and load factor, the paper's dimensionless ratio
a_pk s_pk / v0^2 over the first compression and the energy balance error; writes a plot of the
strut force against the stroke (landing.png) and the time series (landing.csv).

    python examples/landing.py [--fmu target/fmu/OleoStrut.fmu] [--out out] [--set NAME=VALUE ...]

``--set`` passes start values, e.g. the single-stage strut of MODEL.md §9:
    --set gas.primary.volume=1.6084954386379742e-3 --set gas.primary.pressure=1927750.997056718
    --set gas.secondary.volume=0
"""

from __future__ import annotations

import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")  # no display on CI or over ssh
import matplotlib.pyplot as plt  # noqa: E402
import fmpy  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import oleostrut_metrics as om  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def parse_start_value(text: str):
    name, sep, value = text.partition("=")
    if not sep:
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {text!r}")
    try:
        return name, (int(value) if value.lstrip("+-").isdigit() else float(value))
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {value!r}") from None


def plot(result, metrics: om.LandingMetrics, path: str) -> None:
    k = om.first_compression(result)
    fig, ax = plt.subplots(figsize=(7, 5), dpi=120)
    s_mm, f_kn = result["strut.stroke"] * 1e3, result["strut.force"] / 1e3
    ax.plot(s_mm, f_kn, color="0.75", lw=1, label="whole run")
    ax.plot(s_mm[: k + 1], f_kn[: k + 1], color="C0", lw=2, label="first compression")
    ax.plot(s_mm[: k + 1], result["strut.gas_force"][: k + 1] / 1e3, "C1--", lw=1, label="gas force")
    ax.plot([metrics.stroke_peak * 1e3], [result["strut.force"][k] / 1e3], "C3o", label="peak stroke")
    ax.set_xlabel("stroke s [mm]")
    ax.set_ylabel("strut force $F_s$ [kN]")
    ax.set_title(
        f"OleoStrut landing: $F_{{pk}}$ = {metrics.force_peak / 1e3:.1f} kN, "
        f"$s_{{pk}}$ = {metrics.stroke_peak * 1e3:.1f} mm, "
        f"$a_{{pk}}s_{{pk}}/v_0^2$ = {metrics.ratio:.3f}",
        fontsize=10,
    )
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fmu", default=os.path.join(ROOT, "target", "fmu", "OleoStrut.fmu"))
    ap.add_argument("--out", default=os.path.join(ROOT, "out"), help="folder for landing.png and landing.csv")
    ap.add_argument("--set", dest="start_values", type=parse_start_value, action="append", default=[],
                    metavar="NAME=VALUE", help="start value of a parameter (repeatable)")
    args = ap.parse_args(argv)

    if not os.path.isfile(args.fmu):
        print(f"error: {args.fmu} not found; build it with: bash scripts/build-fmu.sh", file=sys.stderr)
        return 1
    start_values = dict(args.start_values)
    md = fmpy.read_model_description(args.fmu)
    exp = md.defaultExperiment
    # output_interval must be given: without it FMPy doubles the 1 ms step until <= 1000 samples.
    result = fmpy.simulate_fmu(
        args.fmu,
        start_time=float(exp.startTime),
        stop_time=float(exp.stopTime),
        relative_tolerance=float(exp.tolerance),
        output_interval=float(exp.stepSize),
        start_values=start_values,
    )
    params = om.parameters(md, start_values)
    metrics = om.landing_metrics(result, params)

    print(f"OleoStrut landing: v0 = {params['initial.sink_speed']} m/s, lift fraction "
          f"{params['lift_fraction']:.4g}, {exp.stopTime} s at {exp.stepSize} s steps, tolerance {exp.tolerance}")
    print(om.format_landing(metrics))

    os.makedirs(args.out, exist_ok=True)
    png, csv = os.path.join(args.out, "landing.png"), os.path.join(args.out, "landing.csv")
    plot(result, metrics, png)
    om.write_csv(csv, result)
    print(f"wrote {png}")
    print(f"wrote {csv}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
