"""Opens both XDMF sidecars of a recording with ParaView's readers (legacy
XDMF Reader for .xdmf2, Xdmf3 Reader T for .xdmf) and checks time steps,
point and cell counts, arrays and a few values. Usage (pvpython or pvbatch):
    check_paraview.py /ABSOLUTE/FILE.h5 DISCS TIMES RADIUS0 FRAME CONTACTS_OF_FRAME X0_OF_FRAME
Exits non-zero with a message on the first mismatch."""
import sys

from paraview import servermanager as sm
from paraview.simple import XDMFReader, Xdmf3ReaderT


def check(cond, message):
    if not cond:
        print(f"check_paraview: {message}", flush=True)
        sys.exit(1)


h5, discs, times, radius0 = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4])
frame, contacts, x0 = int(sys.argv[5]), int(sys.argv[6]), float(sys.argv[7])
base = h5[: -len(".h5")]
for name, reader in [(base + ".xdmf2", lambda f: XDMFReader(FileNames=[f])), (base + ".xdmf", lambda f: Xdmf3ReaderT(FileName=[f]))]:
    r = reader(name)
    r.UpdatePipelineInformation()
    steps = list(r.TimestepValues)
    check(len(steps) == times, f"{name}: {len(steps)} time steps, expected {times}")
    r.UpdatePipeline(steps[frame])
    data = sm.Fetch(r)
    it = data.NewIterator()
    it.InitTraversal()
    blocks = []
    while not it.IsDoneWithTraversal():
        blocks.append(it.GetCurrentDataObject())
        it.GoToNextItem()
    points = [b for b in blocks if b.GetPointData().GetArray("radius") is not None and b.GetNumberOfPoints() == discs]
    check(points, f"{name}: no block of {discs} points at time {steps[frame]}")
    d = points[0]
    pd = d.GetPointData()
    for array in ["radius", "grain", "velocity"]:
        check(pd.GetArray(array) is not None, f"{name}: no point array {array}")
    check(abs(pd.GetArray("radius").GetValue(0) - radius0) < 1e-12, f"{name}: radius of disc 0")
    check(abs(d.GetPoint(0)[0] - x0) < 1e-12, f"{name}: x of disc 0 is {d.GetPoint(0)[0]}, expected {x0}")
    segments = [b for b in blocks if b.GetCellData().GetArray("normal_force") is not None]
    check(segments, f"{name}: no contact block at time {steps[frame]}")
    check(segments[0].GetNumberOfCells() == contacts, f"{name}: {segments[0].GetNumberOfCells()} contacts, expected {contacts}")
    print(f"check_paraview: {name}: {len(steps)} times, {discs} points, {contacts} contact segments", flush=True)
