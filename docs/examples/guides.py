#!/usr/bin/python3
"""Train the bundled demonstrations, plot the guides (the paper's Fig. 6) and a tick sweep.

    PYTHONPATH=build/host-release/python MPLBACKEND=Agg /usr/bin/python3 docs/examples/guides.py OUT_DIR

Writes OUT_DIR/guides.png: per axis, the demonstrations (coloured by the guide they were
clustered into) against the phase, each guide's mean mu_vm(s) and its +-2 sigma band from
Sigma_vm(s) (eq. 20); and a top view with the Gaussians' 2-sigma ellipses. And
OUT_DIR/tick_sweep.png: the hand moved sideways across guide 1 at mid-phase, the core's
tick (float, as on the M4F) in soft and hard mode: each guide's weight and |F_res|.
"""
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import pvg  # noqa: E402

READY_Q_RAD = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


def ellipse(mean, cov, sigmas=2.0, points=60):
    w, v = np.linalg.eigh(cov)
    t = np.linspace(0, 2 * np.pi, points)
    circle = np.stack([np.cos(t), np.sin(t)])
    return mean[:, None] + v @ (sigmas * np.sqrt(np.maximum(w, 0))[:, None] * circle)


def plot_guides(guides, demos_dir, out):
    report = guides.report
    inputs = report["inputs"]
    members = {}
    for cluster in report["clustering"]["clusters"]:
        if cluster["guide"]:
            members[cluster["guide"]] = [inputs[i]["source"] for i in cluster["member_indices"]]
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    s = np.linspace(0, 1, 200)
    fig, axes = plt.subplots(1, 4, figsize=(17, 4.2))
    for n, (gid, name) in enumerate(zip(guides.ids, guides.names)):
        colour = colours[n % len(colours)]
        for source in members.get(gid, []):
            d = np.loadtxt(source, delimiter=",", skiprows=1)
            phase = (d[:, 0] - d[0, 0]) / (d[-1, 0] - d[0, 0])
            for a in range(3):
                axes[a].plot(phase, d[:, 1 + a], color=colour, alpha=0.25, lw=0.8)
            axes[3].plot(d[:, 1], d[:, 2], color=colour, alpha=0.25, lw=0.8)
        mean, _, cov = guides.evaluate(s, guide=n)
        sigma = np.sqrt(np.stack([cov[:, a, a] for a in range(3)], axis=1))
        for a in range(3):
            axes[a].plot(s, mean[:, a], color=colour, lw=2, label=f"guide {gid} '{name}'")
            axes[a].fill_between(s, mean[:, a] - 2 * sigma[:, a], mean[:, a] + 2 * sigma[:, a], color=colour,
                                 alpha=0.3)
        axes[3].plot(mean[:, 0], mean[:, 1], color=colour, lw=2)
        for phase in np.linspace(0.05, 0.95, 10):
            m, _, c = guides.evaluate(np.array([phase]), guide=n)
            e = ellipse(m[0, :2], c[0, :2, :2])
            axes[3].plot(e[0], e[1], color=colour, lw=0.8)
    for a, axis in enumerate("xyz"):
        axes[a].set_xlabel("phase s [1] (time-normalised for the demonstrations)")
        axes[a].set_ylabel(f"{axis} [m]")
        axes[a].set_title(f"{axis}: demonstrations, mean and +-2 sigma (eq. 20)")
    axes[0].legend(loc="best", fontsize=8)
    axes[3].set_xlabel("x [m]")
    axes[3].set_ylabel("y [m]")
    axes[3].set_title("top view, 2-sigma ellipses of Sigma_vm")
    axes[3].set_aspect("equal", adjustable="datalim")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def tool_jacobian(engine, q, step=1e-6):
    """d x_r / d q by central differences of the engine's own forward kinematics."""
    cols = []
    for j in range(len(q)):
        dq = np.zeros_like(q)
        dq[j] = step
        engine.reset()
        plus = engine.tick(q + dq, np.zeros_like(q))["tool_position_m"]
        engine.reset()
        minus = engine.tick(q - dq, np.zeros_like(q))["tool_position_m"]
        cols.append((plus - minus) / (2 * step))
    return np.array(cols).T


def hand_at(engine, q, target, iterations=30):
    """Joint angles that put the tool at `target` (damped least squares on the engine's FK)."""
    for _ in range(iterations):
        engine.reset()
        x = engine.tick(q, np.zeros_like(q))["tool_position_m"]
        j = tool_jacobian(engine, q)
        q = q + j.T @ np.linalg.solve(j @ j.T + 1e-6 * np.eye(3), target - x)
    return q


def plot_sweep(guides, out):
    mean, tangent, _ = guides.evaluate(np.array([0.5]), guide=0)
    side = np.cross(tangent[0], [0.0, 0.0, 1.0])
    side /= np.linalg.norm(side)
    offsets_m = np.linspace(-0.08, 0.08, 25)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    solver = pvg.Engine(guides, scalar="double")
    q = READY_Q_RAD.copy()
    poses = []
    for d in offsets_m:
        q = hand_at(solver, q, mean[0] + d * side)
        poses.append(q.copy())
    for mode, style in (("soft", "-"), ("hard", "--")):
        weights, force = [], []
        for q in poses:
            engine = pvg.Engine(guides, scalar="float")
            engine.mode = mode
            for _ in range(1500):  # the carts settle on the hand's phase (~0.8 s from phase 0)
                tick = engine.tick(q, np.zeros_like(q))
            weights.append(tick["weight"])
            force.append(np.linalg.norm(tick["force_n"]))
        weights = np.array(weights)
        for n, gid in enumerate(guides.ids):
            axes[0].plot(offsets_m * 100, weights[:, n], style, label=f"{mode}: guide {gid}")
        axes[1].plot(offsets_m * 100, force, style, label=mode)
    axes[0].set_xlabel("hand offset across guide 1 at s = 0.5 [cm]")
    axes[0].set_ylabel("weight [1]")
    axes[0].set_title("weights after 1500 ticks (float core)")
    axes[0].legend(fontsize=8)
    axes[1].set_xlabel("hand offset across guide 1 at s = 0.5 [cm]")
    axes[1].set_ylabel("|F_res| [N]")
    axes[1].set_title("guide force (soft fades out, hard pulls back)")
    axes[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main(out_dir):
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    guides = pvg.train(str(Path(pvg.data_dir) / "demos"))
    print(f"pvg {pvg.__version__}: trained {len(guides)} guides {guides.names} "
          f"with {guides.gaussians} Gaussians")
    plot_guides(guides, Path(pvg.data_dir) / "demos", out / "guides.png")
    plot_sweep(guides, out / "tick_sweep.png")
    for name in ("guides.png", "tick_sweep.png"):
        path = out / name
        assert path.stat().st_size > 10_000, f"{path} is too small to be a plot"
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "pvg-example"))
