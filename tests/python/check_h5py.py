"""Opens a recording with h5py and checks its layout, shapes, units and a
few values against what `sim` reported. Usage:
    check_h5py.py FILE.h5 DISCS GRAINS H0
Exits non-zero with a message on the first mismatch."""
import sys

import h5py
import numpy as np


def check(cond, message):
    if not cond:
        sys.exit(f"check_h5py: {message}")


path, discs, grains, h0 = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4])
with h5py.File(path, "r") as f:
    check(list(f["h5md"].attrs["version"]) == [1, 1], "h5md version")
    check(f.attrs["schema_version"] == 1, "schema version")
    check(f["h5md/creator"].attrs["name"] == "sim", "creator")
    check(f["particles/discs/box"].attrs["dimension"] == 2, "box dimension")
    pos = f["particles/discs/position"]
    frames = pos["value"].shape[0]
    check(pos["value"].shape == (frames, discs, 2), f"position shape {pos['value'].shape}")
    check(pos["value"].attrs["unit"] == "L", "position unit")
    check(f["particles/discs/velocity/value"].attrs["unit"] == "L T-1", "velocity unit")
    check(pos["time"].attrs["unit"] == "T", "time unit")
    check(pos["time"].attrs["origin"] == "wall removal", "time origin")
    # step and time are shared (hard links: the same object).
    for element in ["particles/discs/velocity", "particles/grains/orientation", "observables/phase"]:
        check(f[element + "/time"] == pos["time"], f"{element}/time is not the shared time")
    check(f["particles/grains/orientation/value"].shape == (frames, grains), "orientation shape")
    check(f["particles/discs/radius"].shape == (discs,), "radius shape")
    check(f["run"].attrs["status"] == "completed", f"status {f['run'].attrs['status']}")
    check(f["run"].attrs["frames"] == frames, "frames attribute")
    check(abs(f["run"].attrs["initial_height"] - h0) <= 5e-5 * h0, f"H0 {f['run'].attrs['initial_height']} vs {h0}")
    # H0 is the top of the highest disc in the prepared state (t = 0, preparation).
    time = pos["time"][:]
    phase = f["observables/phase/value"][:]
    k = int(np.where((phase == 0) & (time == 0.0))[0][0])
    top = np.max(pos["value"][k, :, 1] + f["particles/discs/radius"][:])
    check(abs(top - f["run"].attrs["initial_height"]) < 1e-12, f"top of frame {k}: {top}")
    check(np.all(np.diff(time[phase == 1]) > 0), "collapse times increase")
    check(np.all(time[phase == 0] <= 0), "preparation times are not after wall removal")
    # Ragged contacts: a frame's rows are first .. first + count, pairs i < j < N.
    first = f["contacts/first/value"][:]
    count = f["contacts/count/value"][:]
    rec = f["contacts/recorded/value"][:]
    last = frames - 1
    check(rec[last] == 1, "final frame has contacts")
    pairs = f["contacts/pair"][first[last]:first[last] + count[last]]
    check(np.all(pairs[:, 0] < pairs[:, 1]) and np.all(pairs < discs), "pair indices")
    x = pos["value"][last]
    r = f["particles/discs/radius"][:]
    overlap = r[pairs[:, 0]] + r[pairs[:, 1]] - np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1)
    stored = f["contacts/overlap"][first[last]:first[last] + count[last]]
    check(np.allclose(overlap, stored, rtol=0, atol=1e-12), "overlap from positions")
    print(f"check_h5py: {path}: {frames} frames of {discs} discs, {count[last]} contacts in the last, H0 = {h0}")
