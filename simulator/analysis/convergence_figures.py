"""Figures and tables of the error-against-run-time study (issue 7), for the report."""
from __future__ import annotations

import math
from pathlib import Path

import matplotlib
import matplotlib.ticker

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from simulator.io import atomic_path  # noqa: E402
from simulator.studies import fluid_convergence, shear_convergence  # noqa: E402

LABELS = {"mu": r"$\mu$", "phi": r"$\Phi$", "Im": r"$I_m$ ($\alpha_v = 2$)"}


def _save(fig, path) -> Path:
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=120)
    plt.close(fig)
    return Path(path)


def fluid_figure(table: pd.DataFrame, path) -> Path:
    """Error against wall time (log-log) of each fluid/coupling benchmark, with its order over
    the levels above twice the reference's precision; the others open markers."""
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for name, g in table.groupby("benchmark"):
        g = g.sort_values("level")
        precision = (g["reference_precision"] if "reference_precision" in g
                     else pd.Series(0.0, index=g.index))
        order = fluid_convergence.observed_order(g["level"], g["error"], precision)
        if math.isfinite(order):
            label = f"{name} (order {order:.2f})"
        elif (precision > 0).any():
            label = f"{name} (at the reference's precision)"
        else:
            label = f"{name} (round-off)"
        (line,) = ax.loglog(g["wall_time_s"], g["error"], "o-", label=label)
        below = ~fluid_convergence.resolved(g["error"], precision) & (precision > 0).values
        if below.any():
            ax.loglog(g["wall_time_s"][below], g["error"][below], "o", mfc="white",
                      color=line.get_color())
        for _, r in g.iterrows():
            ax.annotate(f"{r['level']}", (r["wall_time_s"], r["error"]), fontsize=7,
                        textcoords="offset points", xytext=(3, 3), color=line.get_color())
    ax.set_xlabel("wall time [s] (one core)")
    ax.set_ylabel("relative error")
    ax.set_title("Fluid and coupling benchmarks: error against run time\n"
                 "(labels: nodes per wavelength / width / diameter)", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return _save(fig, path)


def shear_figure(assessed: pd.DataFrame, path) -> Path:
    """Signed error of mu, Phi, Im against wall time per case, size, averaging and grain
    boundary (solid lines: the default, dashed with open markers: another), with twice the
    statistical band as error bars (a bar that crosses zero: error below the noise); labels
    give d/dx."""
    ok = assessed[assessed["status"] == "ok"]
    cases = sorted(ok["case"].unique()) or ["(none ran)"]
    fig, axes = plt.subplots(len(cases), 3, figsize=(12, 3.6 * len(cases)), squeeze=False)
    styles = {("small", "long"): ("o", "C0"), ("small", "short"): ("o", "C1"),
              ("large", "long"): ("s", "C2"), ("large", "short"): ("s", "C3")}
    for row, case in zip(axes, cases):
        for ax, q in zip(row, shear_convergence.QUANTITIES):
            groups = ok[ok["case"] == case].groupby(["size", "averaging", "boundary"])
            for (size, avg, boundary), g in groups:
                if q + "_error" not in g:
                    continue
                g = g.sort_values("wall_time_s")
                finest = g["h"] == g["h"].min()
                # the finest level is the reference unless Richardson extrapolated: hide its 0
                show = ~finest | np.isfinite(g[q + "_order"])
                marker, color = styles.get((size, avg), ("^", "k"))
                default = boundary == shear_convergence.DEFAULT_BOUNDARY
                ax.errorbar(g["wall_time_s"][show], g[q + "_error"][show],
                            yerr=2 * g[q + "_band"][show], fmt=marker + ("-" if default else "--"),
                            color=color, mfc=color if default else "none", capsize=2,
                            label=f"{size}, {avg} averaging, {boundary}")
                for _, r in g[show].iterrows():
                    ax.annotate(f"{r['d_over_dx']:g}", (r["wall_time_s"], r[q + "_error"]),
                                fontsize=7, textcoords="offset points", xytext=(3, 3))
            ax.axhline(0.0, color="0.5", lw=0.8)
            ax.set_xscale("log")
            ax.xaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
            ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
            ax.set_xlabel("wall time [s] (one core)")
            ax.set_ylabel(f"error of {LABELS[q]} (vs reference)")
            ax.set_title(f"{case}: {LABELS[q]} (labels: d/dx)", fontsize=9)
        row[0].legend(fontsize=7)
    fig.tight_layout()
    return _save(fig, path)


def write_table(table: pd.DataFrame, path) -> Path:
    with atomic_path(path) as tmp:
        table.to_csv(tmp, index=False, float_format="%.6g")
    return Path(path)
