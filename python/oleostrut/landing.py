"""``oleostrut landing``: simulate the default landing of OleoStrut.fmu through FMPy
(docs/oleostrut.md §8.2) and report it.

Prints the peak strut force, stroke and load factor, the paper's dimensionless ratio
a_pk s_pk / v0^2 over the first compression and the energy balance error; writes a plot of the
strut force against the stroke (landing.png) and the time series (landing.csv).

    oleostrut landing [--fmu target/fmu/OleoStrut.fmu] [--out out] [--set NAME=VALUE ...]
        [--config single|double]

``--set`` passes start values; ``--config single`` is the single-stage strut of docs/oleostrut.md §9
(configurations.SINGLE_STAGE), ``--set`` values apply on top of it.
"""

from __future__ import annotations

import argparse
import os
import sys

import fmpy

from . import configurations, metrics, paths


def parse_start_value(text: str):
    name, sep, value = text.partition("=")
    if not sep:
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {text!r}")
    try:
        return name, (int(value) if value.lstrip("+-").isdigit() else float(value))
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {value!r}") from None


def plot(result, m: dict, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")  # no display on CI or over ssh
    import matplotlib.pyplot as plt

    k = metrics.first_compression(result)
    fig, ax = plt.subplots(figsize=(7, 5), dpi=120)
    s_mm, f_kn = result["strut.stroke"] * 1e3, result["strut.force"] / 1e3
    gas_kn = result["strut.gas_force"][: k + 1] / 1e3
    ax.plot(s_mm, f_kn, color="0.75", lw=1, label="whole run")
    ax.plot(s_mm[: k + 1], f_kn[: k + 1], color="C0", lw=2, label="first compression")
    ax.plot(s_mm[: k + 1], gas_kn, "C1--", lw=1, label="gas force")
    ax.plot([m["stroke_peak"] * 1e3], [f_kn[k]], "C3o", label="peak stroke")
    ax.set_xlabel("stroke s [mm]")
    ax.set_ylabel("strut force $F_s$ [kN]")
    ax.set_title(
        f"OleoStrut landing: $F_{{pk}}$ = {m['force_peak'] / 1e3:.1f} kN, "
        f"$s_{{pk}}$ = {m['stroke_peak'] * 1e3:.1f} mm, "
        f"$a_{{pk}}s_{{pk}}/v_0^2$ = {m['ratio']:.3f}",
        fontsize=10,
    )
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def parser() -> argparse.ArgumentParser:
    ap = paths.command_parser("landing", __doc__)
    ap.add_argument("--out", default=paths.OUT, help="folder for landing.png and landing.csv")
    ap.add_argument(
        "--config",
        choices=sorted(configurations.CONFIGS),
        help="start from this configuration's charge (default: the FMU's defaults, double stage)",
    )
    configurations.add_set_option(
        ap,
        dest="start_values",
        type=parse_start_value,
        metavar="NAME=VALUE",
        help="start value of a parameter (repeatable)",
    )
    return ap


def main(argv=None) -> int:
    args = parser().parse_args(argv)
    if not os.path.isfile(args.fmu):
        print(
            f"error: {args.fmu} not found; build it with: bash scripts/build-fmu.sh",
            file=sys.stderr,
        )
        return 1
    start_values = dict(configurations.CONFIGS[args.config]) if args.config else {}
    start_values.update(args.start_values)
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
    params = configurations.parameters(md, start_values)
    m = metrics.landing_metrics(result, params)

    print(
        f"OleoStrut landing: v0 = {params['initial.sink_speed']} m/s, lift fraction "
        f"{params['lift_fraction']:.4g}, {exp.stopTime} s at {exp.stepSize} s steps, "
        f"tolerance {exp.tolerance}"
    )
    print(metrics.format_landing(m))

    os.makedirs(args.out, exist_ok=True)
    png, csv = os.path.join(args.out, "landing.png"), os.path.join(args.out, "landing.csv")
    plot(result, m, png)
    metrics.write_csv(csv, result)
    print(f"wrote {png}")
    print(f"wrote {csv}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
