"""The airframe co-simulation example: three OleoStrut gears on a rigid airframe, as SSP 1.0
packages, run on the Ecos engine and cross-checked with the FMPy master.

For each scenario (oleostrut.ssp.system: level, nose-up and rolled landing; taxi over a bump under
the right main gear):
* Ecos runs the .ssp at 1 ms communication steps (the engine of the example);
* the FMPy master (master.py) runs the same .ssp with Ecos's algorithm ("jacobi"): the
  two engines must agree to round-off (stated tolerance 1e-9 of the peak gear force);
* the FMPy master runs it with Gauss-Seidel exchange and input derivatives at 0.25 ms, an
  independent, more accurate solution: the difference to Ecos is Ecos's coupling error at 1 ms.
It prints the peak gear loads and writes plots of gear forces, strokes and attitude to
target/cosim/<scenario>.png, and the time series to target/cosim/<scenario>.csv.

    oleostrut cosim [--quick] [--scenario NAME ...]
"""

import os
import textwrap

import numpy as np

from .. import paths
from ..ssp.system import GEARS, SCENARIOS
from .ecos import run_ecos
from .master import run_ssp

STEP = 1e-3
FINE_STEP = 2.5e-4
#: Ecos and the FMPy master running Ecos's algorithm agree to this fraction of the peak force.
ENGINE_TOLERANCE = 1e-9


def record_list():
    rec = []
    for gear in GEARS:
        rec += [(gear, "strut.force"), (gear, "strut.stroke"), (gear, "tire.force")]
    rec += [
        ("airframe", "heave.position"),
        ("airframe", "pitch.angle"),
        ("airframe", "roll.angle"),
        ("airframe", "load_factor"),
    ]
    return rec


def road_of(scenario):
    if scenario.bump is None:
        return None
    gear, bump = scenario.bump

    def road(t):
        z, zd = bump.at(t)
        return {(gear, "road.height"): z, (gear, "road.rate"): zd}

    return road


def run_scenario(scenario, ssp_dir, stop_time=None, fine=True):
    """Ecos, FMPy-jacobi and (optionally) FMPy Gauss-Seidel with derivatives at FINE_STEP."""
    T = stop_time or scenario.stop_time
    ssp = os.path.join(ssp_dir, scenario.name + ".ssp")
    rec, road = record_list(), road_of(scenario)
    runs = {
        "ecos": run_ecos(ssp, scenario.name, T, STEP, rec, road=road),
        "fmpy-jacobi": run_ssp(ssp, T, STEP, rec, scheme="jacobi", road=road),
    }
    if fine:
        runs["fmpy-fine"] = run_ssp(ssp, T, FINE_STEP, rec, derivatives=True, road=road)
    return runs


def compare(runs):
    """{metric: value}: engine agreement and the difference to the fine solution."""
    e, j = runs["ecos"], runs["fmpy-jacobi"]
    forces = [f"{g}.strut.force" for g in GEARS]
    peak = max(np.max(np.abs(e[k])) for k in forces)
    out = {"peak": peak, "engines": max(np.max(np.abs(e[k] - j[k])) for k in forces) / peak}
    if "fmpy-fine" in runs:
        f = runs["fmpy-fine"]
        m = int(round(STEP / FINE_STEP))
        out["vs_fine"] = max(np.max(np.abs(e[k] - f[k][::m])) for k in forces) / peak
        out["peak_vs_fine"] = max(abs(np.max(e[k]) - np.max(f[k])) for k in forces) / peak
    return out


def summary(name, runs, metrics):
    e = runs["ecos"]
    T = e["time"][-1]
    lines = [
        "{} ({:.2f} s simulated, Ecos {:.1f} ms wall = {:.1f} ms per simulated second)".format(
            name, T, 1e3 * e["wall_time"], 1e3 * e["wall_time"] / T
        )
    ]
    for g in GEARS:
        force, stroke = e[g + ".strut.force"], e[g + ".strut.stroke"]
        lines.append(
            f"  {g:<5} peak gear force {np.max(force) / 1e3:7.1f} kN at "
            f"t = {e['time'][np.argmax(force)]:.3f} s, peak stroke {1e3 * np.max(stroke):5.1f} mm"
        )
    lines.append(
        "  peak load factor {:.3f}, pitch {:+.2f}..{:+.2f} deg, roll {:+.2f}..{:+.2f} deg".format(
            np.max(e["airframe.load_factor"]),
            np.degrees(e["airframe.pitch.angle"].min()),
            np.degrees(e["airframe.pitch.angle"].max()),
            np.degrees(e["airframe.roll.angle"].min()),
            np.degrees(e["airframe.roll.angle"].max()),
        )
    )
    lines.append(
        "  Ecos vs FMPy (same algorithm): max|dF|/F_peak = {:.1e} (tolerance {:.0e})".format(
            metrics["engines"], ENGINE_TOLERANCE
        )
    )
    if "vs_fine" in metrics:
        lines.append(
            "  Ecos 1 ms vs FMPy Gauss-Seidel + input derivatives 0.25 ms: "
            "max|dF|/F_peak = {:.1e}, peak-force difference {:.1e}".format(
                metrics["vs_fine"], metrics["peak_vs_fine"]
            )
        )
    return "\n".join(lines)


def plot(name, description, runs, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    e = runs["ecos"]
    f = runs.get("fmpy-fine")
    t = e["time"]
    fig, ax = plt.subplots(3, 1, figsize=(9, 10), sharex=True)
    for g in GEARS:
        (line,) = ax[0].plot(t, e[g + ".strut.force"] / 1e3, label=g + " (Ecos, 1 ms)")
        ax[1].plot(t, 1e3 * e[g + ".strut.stroke"], color=line.get_color(), label=g)
        if f is not None:
            ax[0].plot(f["time"], f[g + ".strut.force"] / 1e3, ":", color="k", lw=0.8)
    if f is not None:
        ax[0].plot([], [], ":", color="k", lw=0.8, label="FMPy, 0.25 ms + derivatives")
    ax[0].set_ylabel("gear (strut) force [kN]")
    ax[1].set_ylabel("stroke [mm]")
    ax[2].plot(t, np.degrees(e["airframe.pitch.angle"]), label="pitch (nose up +)")
    ax[2].plot(t, np.degrees(e["airframe.roll.angle"]), label="roll (right wing down +)")
    ax2 = ax[2].twinx()
    ax2.plot(t, 1e3 * e["airframe.heave.position"], "k--", lw=0.8, label="heave")
    ax2.set_ylabel("heave of the CG [mm]")
    ax[2].set_ylabel("attitude [deg]")
    ax[2].set_xlabel("time [s]")
    for a in ax:
        a.grid(True, alpha=0.3)
        a.legend(loc="upper right", fontsize=8)
    ax[0].set_title("\n".join(textwrap.wrap(f"{name}: {description}", 90)), fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_csv(runs, path):
    e = runs["ecos"]
    keys = ["time"] + [k for k in e if k not in ("time", "wall_time")]
    np.savetxt(
        path,
        np.column_stack([e[k] for k in keys]),
        delimiter=",",
        header=",".join(keys),
        comments="",
    )


def main(argv=None) -> int:
    ap = paths.command_parser("cosim", __doc__, fmu=False)
    ap.add_argument("--ssp-dir", default=paths.SSP_DIR)
    ap.add_argument("--out", default=os.path.join(paths.ROOT, "target", "cosim"))
    ap.add_argument("--scenario", action="append", choices=sorted(SCENARIOS))
    ap.add_argument("--quick", action="store_true", help="0.4 s per scenario, no plots")
    args = ap.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    failed = False
    for name in args.scenario or SCENARIOS:
        s = SCENARIOS[name]
        runs = run_scenario(s, args.ssp_dir, stop_time=0.4 if args.quick else None)
        metrics = compare(runs)
        print(summary(name, runs, metrics))
        failed |= not metrics["engines"] <= ENGINE_TOLERANCE
        if not args.quick:
            plot(name, s.description, runs, os.path.join(args.out, name + ".png"))
            write_csv(runs, os.path.join(args.out, name + ".csv"))
    if not args.quick:
        print("plots and time series in", os.path.relpath(args.out))
    if failed:
        print(f"error: Ecos and the FMPy master disagree beyond {ENGINE_TOLERANCE:g}")
        return 1
    return 0
