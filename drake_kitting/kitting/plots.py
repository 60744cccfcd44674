"""Plots of a kitting cycle's abstract data against time, with the phase boundaries (as the
paper's figures show them): Δx, f_hnd, f_fng, Δf_fng, |v_arm|, |q̇_act|."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

PANELS = (
    ("delta_x", "Δx", ("x [m]", "y [m]", "z [m]", "rx [rad]", "ry [rad]", "rz [rad]"), 1.0),
    ("f_hnd", "f_hnd [N]", ("x", "y", "z"), 1.0),
    ("f_fng", "f_fng [mm]", ("finger 1", "finger 2", "finger 3"), 1000.0),
    ("delta_f_fng", "Δf_fng", ("finger 1", "finger 2", "finger 3"), 1.0),
    ("v_arm_norm", "|v_arm| [m/s]", ("|v_arm|",), 1.0),
    ("qdot_act_norm", "|q̇_act| [rad/s]", ("|q̇_act|",), 1.0),
)


def plot_abstract_data(trial, path: str, title: str = "") -> None:
    """Write a PNG of the logged abstract data of ``trial`` with its phase boundaries."""
    phases = trial.controller.phase_log(trial.context)
    fig, axes = plt.subplots(len(PANELS), 1, figsize=(10, 13), sharex=True)
    for ax, (name, label, legends, scale) in zip(axes, PANELS, strict=True):
        log = trial.log(name)
        t, data = log.sample_times(), log.data()
        rows = range(min(len(legends), data.shape[0]))
        for r in rows:
            ax.plot(t, scale * data[r], lw=1.0, label=legends[r])
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        if len(legends) > 1:
            ax.legend(loc="upper right", fontsize=7, ncol=3)
        for p in phases:
            ax.axvline(p["t_start"], color="k", lw=0.5, alpha=0.4)
    top = axes[0]
    for p in phases:
        end = p["t_end"] if p["t_end"] is not None else p["t_start"]
        top.text(
            0.5 * (p["t_start"] + end),
            1.02,
            p["name"],
            rotation=60,
            fontsize=6,
            transform=top.get_xaxis_transform(),
            ha="left",
            va="bottom",
        )
    axes[-1].set_xlabel("time [s]")
    if title:
        fig.suptitle(title, y=0.995)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
