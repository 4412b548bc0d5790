"""Draws one frame of a recorded run with matplotlib: the discs, coloured
by speed, and the force chains over them, each contact a segment whose
width and colour grow with its normal force.

    python plot_frame.py out/small.h5 -o frame.png            # the last frame
    python plot_frame.py out/small.h5 --time 2.5 -o frame.png  # the frame nearest t = 2.5 T

Needs the frame's contacts (record.<phase>.contacts in the scene); without
them it draws the discs alone and says so.
"""

import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import EllipseCollection, LineCollection  # noqa: E402

from recording import Recording  # noqa: E402


def main(argv):
    p = argparse.ArgumentParser(description="One frame of a recorded run, with its force chains.")
    p.add_argument("file")
    p.add_argument("-o", "--output", required=True, help="picture to write (PNG, PDF, SVG: by its extension)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--frame", type=int, help="frame index (negative counts from the end)")
    g.add_argument("--time", type=float, help="time since wall removal (T); the nearest frame is drawn")
    p.add_argument("--width", type=float, default=10.0, help="figure width in inches (default 10)")
    a = p.parse_args(argv)

    with Recording(a.file) as run:
        k = -1 if a.frame is None else a.frame
        if a.time is not None:
            k = int(np.argmin(np.abs(run.times - a.time)))
        k = run._frame_index(k)
        fr = run.frame(k)
        x, r = fr["position"], run.radius
        speed = np.linalg.norm(fr["velocity"], axis=1)
        try:
            segments, force = run.chain_segments(k)
        except LookupError as e:
            print(f"plot_frame.py: {e}; drawing the discs alone", file=sys.stderr)
            segments, force = None, None

        lo, hi = (x - r[:, None]).min(axis=0), (x + r[:, None]).max(axis=0)
        pad = 0.05 * (hi - lo).max()
        aspect = (hi[1] - lo[1] + 2 * pad) / (hi[0] - lo[0] + 2 * pad)
        fig, ax = plt.subplots(figsize=(a.width, max(2.5, 0.8 * a.width * aspect + 1.2)), layout="constrained")
        discs = EllipseCollection(
            2 * r, 2 * r, np.zeros_like(r), units="xy", offsets=x, offset_transform=ax.transData,
            cmap="Blues", edgecolors="0.4", linewidths=0.3,
        )
        discs.set_array(speed)
        discs.set_clim(0, max(speed.max(), 1e-12))
        ax.add_collection(discs)
        fig.colorbar(discs, ax=ax, label="disc speed |v| (L T$^{-1}$)", shrink=0.8, pad=0.01)
        if segments is not None and len(force):
            mean = np.abs(force).mean()
            chains = LineCollection(segments, linewidths=np.clip(2.5 * force / mean, 0.2, 6.0), cmap="inferno_r")
            chains.set_array(force)
            chains.set_clim(0, 3 * mean)
            ax.add_collection(chains)
            fig.colorbar(chains, ax=ax, label="normal force $F_n$ (M L T$^{-2}$)\nwidth $\\propto F_n$, colour to 3 × mean", shrink=0.8, pad=0.01)
        for w in run.walls:
            if w["name"] == "floor":
                ax.axhline(w["offset"] / w["normal"][1], color="k", lw=1)
        ax.set_xlim(lo[0] - pad, hi[0] + pad)
        ax.set_ylim(lo[1] - pad, hi[1] + pad)
        ax.set_aspect("equal")
        ax.set_xlabel("x (L)")
        ax.set_ylabel("y (L)")
        phase = "collapse" if run.phase[k] == 1 else "preparation"
        chains_said = "" if segments is None else f", {len(force)} contacts"
        ax.set_title(f"{os.path.basename(a.file)}: frame {k}, t = {run.times[k]:.3f} T ({phase}){chains_said}")
        fig.savefig(a.output, dpi=150)
        print(f"plot_frame.py: wrote {a.output} (frame {k}, t = {run.times[k]:.6g} T)")


if __name__ == "__main__":
    try:
        main(sys.argv[1:])
    except (OSError, ValueError, IndexError) as e:
        sys.exit(f"plot_frame.py: {e}")
