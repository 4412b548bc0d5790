"""Opens both XDMF sidecars of a field file with ParaView's readers (legacy
XDMF Reader for .xdmf2, Xdmf3 Reader T for .xdmf) and checks the time
steps, the grid's points and bounds and one value. Usage (pvpython):
    check_fields_paraview.py /ABSOLUTE/FILE-fields.h5 TIMES NX NY X0 Y0 CELL FRAME CELL_INDEX DENSITY
X0, Y0: the grid's corner; the points are the cell centres. Exits non-zero
with a message on the first mismatch."""
import sys

from paraview import servermanager as sm
from paraview.simple import XDMFReader, Xdmf3ReaderT


def check(cond, message):
    if not cond:
        print(f"check_fields_paraview: {message}", flush=True)
        sys.exit(1)


h5 = sys.argv[1]
times, nx, ny = int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
x0, y0, cell = float(sys.argv[5]), float(sys.argv[6]), float(sys.argv[7])
frame, index, density = int(sys.argv[8]), int(sys.argv[9]), float(sys.argv[10])
base = h5[: -len(".h5")]
for name, reader in [(base + ".xdmf2", lambda f: XDMFReader(FileNames=[f])), (base + ".xdmf", lambda f: Xdmf3ReaderT(FileName=[f]))]:
    r = reader(name)
    r.UpdatePipelineInformation()
    steps = list(r.TimestepValues)
    check(len(steps) == times, f"{name}: {len(steps)} time steps, expected {times}")
    r.UpdatePipeline(steps[frame])
    data = sm.Fetch(r)
    if data.IsA("vtkMultiBlockDataSet"):
        data = data.GetBlock(0)
    check(data.GetNumberOfPoints() == nx * ny, f"{name}: {data.GetNumberOfPoints()} points, expected {nx * ny}")
    b = data.GetBounds()
    lo = (x0 + 0.5 * cell, y0 + 0.5 * cell)
    hi = (x0 + (nx - 0.5) * cell, y0 + (ny - 0.5) * cell)
    for got, want, what in [(b[0], lo[0], "x min"), (b[1], hi[0], "x max"), (b[2], lo[1], "y min"), (b[3], hi[1], "y max")]:
        check(abs(got - want) < 1e-9 * max(1.0, abs(want)), f"{name}: {what} {got}, expected {want}")
    array = data.GetPointData().GetArray("density")
    check(array is not None, f"{name}: no point array density")
    for field in ["velocity_x", "stress_xy", "friction", "inertial_number"]:
        check(data.GetPointData().GetArray(field) is not None, f"{name}: no point array {field}")
    got = array.GetValue(index)
    check(abs(got - density) <= 1e-12 * max(1.0, abs(density)), f"{name}: density of point {index} is {got}, expected {density}")
    print(f"check_fields_paraview: {name}: {len(steps)} times, {nx} x {ny} points", flush=True)
