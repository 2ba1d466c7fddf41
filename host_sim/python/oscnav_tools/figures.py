"""Figures in the style of the paper's Figs. 8-12: estimation error with the filter's
+-1 sigma envelope, for horizontal and vertical position and velocity, clock phase and
frequency."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PANELS = [
    ("Horizontal position error [m]", lambda e: e.horiz_pos, lambda e: e.sig_horiz_pos, True),
    ("Altitude error [m]", lambda e: e.pos[:, 2], lambda e: e.sig_pos[:, 2], False),
    ("Horizontal velocity error [m/s]", lambda e: e.horiz_vel, lambda e: e.sig_horiz_vel, True),
    (
        "Vertical (down) velocity error [m/s]",
        lambda e: e.vel[:, 2],
        lambda e: e.sig_vel[:, 2],
        False,
    ),
    ("Clock phase error [m]", lambda e: e.clock, lambda e: e.sig_clock, False),
    ("Clock frequency error [m/s]", lambda e: e.freq, lambda e: e.sig_freq, False),
]


def shade_phases(ax, e):
    colors = {0: "#dde7f5", 2: "#f5e6dd"}  # calibration, turns
    t, ph = e.t, e.phase
    start = 0
    for i in range(1, len(t) + 1):
        if i == len(t) or ph[i] != ph[start]:
            if ph[start] in colors:
                ax.axvspan(t[start], t[i - 1], color=colors[ph[start]], lw=0, zorder=0)
            start = i


def scenario_figure(e, title: str, path) -> None:
    fig, axes = plt.subplots(3, 2, figsize=(11, 9), sharex=True)
    for ax, (label, err, sig, magnitude) in zip(axes.flat, PANELS, strict=True):
        shade_phases(ax, e)
        s = sig(e)
        ax.plot(e.t, err(e), color="k", lw=1.0, label="estimation error")
        ax.plot(e.t, s, color="tab:red", lw=0.8, ls="--", label="filter 1 sigma")
        if not magnitude:
            ax.plot(e.t, -s, color="tab:red", lw=0.8, ls="--")
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    axes[0, 0].legend(fontsize=7, loc="upper right")
    fig.suptitle(f"{title}\n(blue: stationary calibration, orange: turns)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def comparison_figure(errs: dict, path) -> None:
    fig, axes = plt.subplots(3, 2, figsize=(11, 9), sharex=True)
    for ax, (label, err, _sig, _m) in zip(axes.flat, PANELS, strict=True):
        for name, e in errs.items():
            ax.plot(e.t, err(e), lw=0.9, label=name)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=6, ncol=2)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    fig.suptitle("All scenarios: estimation errors side by side", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def sweep_figure(rows: list, path) -> None:
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.2))
    k = np.array([r["k_g_scale"] for r in rows])
    for ax, key, label in zip(
        axes,
        ["clock_phase_peak_m", "horizontal_velocity_peak_mps", "horizontal_position_peak_m"],
        [
            "peak clock phase error [m]",
            "peak horizontal velocity error [m/s]",
            "peak horizontal position error [m]",
        ],
        strict=True,
    ):
        ax.plot(k, [r[key] for r in rows], "o-")
        ax.set_xlabel("K_g / 1e-9 per g")
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3)
    fig.suptitle(
        "Acceleration sensitivity sweep (paper Q&A: real coefficients up to 4x)", fontsize=10
    )
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
