"""A small reader of `sim`'s recorded files, with h5py and numpy only.

The layout is `schemas/LAYOUT.md` (schema version 1). Units are the
simulation's own: lengths L (mean grain diameter 0.6), times T (g = 9.81),
masses M (grain density 8), forces M L T-2.

    from recording import Recording
    with Recording("out/small.h5") as run:
        print(run.discs, run.frames, run.times[-1])
        frame = run.frame(run.frames - 1)      # positions, velocities, ...
        chains = run.contacts(run.frames - 1)  # pairs and forces of that frame

Run as a script it prints a summary of one frame (the last by default):

    python recording.py out/small.h5 [--frame K]
"""

import argparse
import sys

import h5py
import numpy as np

SCHEMA_VERSION = 1


class Recording:
    """One run's file: static data at open, frames and contacts on demand.

    Attributes read at open: `discs` (N), `grains` (G), `frames` (F),
    `radius` (N, L), `mass` (N, M), `grain` (N, the grain of each disc),
    `times` (F, T since wall removal), `phase` (F: 0 preparation,
    1 collapse), `walls` (list of dicts: name, normal, offset; the wall is
    the line normal . x = offset), `status` and `attrs` (the `run` group's
    attributes: aspect_ratio, runout, final_height, engine_commit, ...).
    """

    def __init__(self, path):
        self.path = path
        try:
            self.file = h5py.File(path, "r")
        except OSError as e:
            raise OSError(f"{path}: not readable as HDF5 ({e})") from None
        f = self.file
        version = f.attrs.get("schema_version")
        if version != SCHEMA_VERSION:
            raise ValueError(f"{path}: schema version {version}, this reader reads {SCHEMA_VERSION}")
        discs = f["particles/discs"]
        self.radius = discs["radius"][()]
        self.mass = discs["mass"][()]
        self.grain = discs["grain"][()]
        self.discs = len(self.radius)
        self.grains = len(f["particles/grains/mass"])
        self.times = discs["position/time"][()]
        self.frames = len(self.times)
        self.phase = f["observables/phase/value"][()]
        walls = f["parameters/walls"]
        self.walls = [
            {"name": n.decode() if isinstance(n, bytes) else n, "normal": walls["normal"][w], "offset": walls["offset"][w]}
            for w, n in enumerate(walls["name"][()])
        ]
        self.attrs = dict(f["run"].attrs)
        self.status = self.attrs.get("status")
        if isinstance(self.status, bytes):
            self.status = self.status.decode()

    def __enter__(self):
        return self

    def __exit__(self, *_):
        self.close()

    def close(self):
        self.file.close()

    def _frame_index(self, k):
        if not -self.frames <= k < self.frames:
            raise IndexError(f"{self.path}: frame {k} of {self.frames}")
        return k % self.frames

    def frame(self, k):
        """Frame k's state: `time` (T), `position` and `velocity` of the
        discs (N x 2; L, L T-1), and of the grains `grain_position`
        (G x 2), `orientation` (G, rad) and `angular_velocity` (G, rad T-1)."""
        k = self._frame_index(k)
        f = self.file
        return {
            "time": self.times[k],
            "position": f["particles/discs/position/value"][k],
            "velocity": f["particles/discs/velocity/value"][k],
            "grain_position": f["particles/grains/position/value"][k],
            "orientation": f["particles/grains/orientation/value"][k],
            "angular_velocity": f["particles/grains/angular_velocity/value"][k],
        }

    def _rows(self, group, k):
        k = self._frame_index(k)
        g = self.file[group]
        if not g["recorded/value"][k]:
            raise LookupError(
                f"{self.path}: frame {k} (t = {self.times[k]:g}) has no contacts recorded "
                "(record.<phase>.contacts in the scene)"
            )
        first, count = int(g["first/value"][k]), int(g["count/value"][k])
        return g, slice(first, first + count)

    def contacts(self, k):
        """Frame k's disc-disc contacts: `pair` (C x 2 disc indices, i < j),
        `normal_force` (C; along n = (x_i - x_j)/|x_i - x_j|, on i),
        `tangential_force` (C; along n turned by +90 degrees), `overlap`
        (C, L), `sliding` (C, 1 at the Coulomb cap), and in runs with
        rolling resistance `rolling_torque` (C, on i; -M_r on j), with EPSD
        rolling resistance `rolling_spring` (C, rad). Rows are those of
        first[k] ... first[k] + count[k] in the flat datasets."""
        g, rows = self._rows("contacts", k)
        names = ["pair", "normal_force", "tangential_force", "overlap", "sliding", "rolling_torque", "rolling_spring"]
        return {name: g[name][rows] for name in names if name in g}

    def wall_contacts(self, k):
        """Frame k's disc-wall contacts: `disc`, `wall` (index into
        `walls`), `normal_force` (along the wall's normal), `tangential_force`,
        `overlap`, `sliding`, and with rolling resistance `rolling_torque`
        (and `rolling_spring` with EPSD)."""
        g, rows = self._rows("wall_contacts", k)
        names = ["disc", "wall", "normal_force", "tangential_force", "overlap", "sliding", "rolling_torque",
                 "rolling_spring"]
        return {name: g[name][rows] for name in names if name in g}

    def chain_segments(self, k):
        """Frame k's force chains as segments: ((C + C_w) x 2 x 2 end points,
        (C + C_w) normal forces). A pair contact joins the two centres; a
        wall contact joins the disc's centre to its contact point, at
        r - overlap/2 from the centre against the wall's normal."""
        x = self.frame(k)["position"]
        pairs, walls = self.contacts(k), self.wall_contacts(k)
        ends = [np.stack([x[pairs["pair"][:, 0]], x[pairs["pair"][:, 1]]], axis=1)]
        normals = np.array([w["normal"] for w in self.walls]).reshape(-1, 2)
        d = walls["disc"]
        reach = self.radius[d] - 0.5 * walls["overlap"]
        point = x[d] - reach[:, None] * normals[walls["wall"]]
        ends.append(np.stack([x[d], point], axis=1))
        return np.concatenate(ends).reshape(-1, 2, 2), np.concatenate([pairs["normal_force"], walls["normal_force"]])


def main(argv):
    p = argparse.ArgumentParser(description="Summary of one frame of a recorded run.")
    p.add_argument("file")
    p.add_argument("--frame", type=int, default=-1, help="frame index (negative counts from the end; default the last)")
    a = p.parse_args(argv)
    with Recording(a.file) as run:
        k = run._frame_index(a.frame)
        fr = run.frame(k)
        print(f"file {a.file}: status {run.status}, {run.discs} discs in {run.grains} grains, {run.frames} frames")
        print(f"frame {k}: t = {float(fr['time'])!r} T, phase {int(run.phase[k])}")
        print(f"disc 0 at x = {float(fr['position'][0, 0])!r}, y = {float(fr['position'][0, 1])!r} L")
        speed = np.linalg.norm(fr["velocity"], axis=1)
        print(f"largest disc speed {float(speed.max())!r} L T-1")
        try:
            c, w = run.contacts(k), run.wall_contacts(k)
            print(f"contacts {len(c['normal_force'])} pair, {len(w['normal_force'])} wall")
            print(f"sum of pair normal forces {float(c['normal_force'].sum())!r} M L T-2")
        except LookupError as e:
            print(e)
        for key in ["aspect_ratio", "runout", "final_height"]:
            if key in run.attrs:
                print(f"{key} {float(run.attrs[key])!r}")


if __name__ == "__main__":
    try:
        main(sys.argv[1:])
    except (OSError, ValueError, IndexError) as e:
        sys.exit(f"recording.py: {e}")
