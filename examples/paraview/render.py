"""Renders one moment of a recorded run in ParaView, as a person would look
at it: the discs as Point Gaussian splats of their own radius, coloured by
speed, and the force chains (disc-disc contacts) as lines coloured by their
normal force, each with a colour bar. Writes a PNG.

    pvpython render.py out/small.xdmf -o deposit.png             # the last time
    pvpython render.py out/small.xdmf -o t1.png --time 1.0       # the time nearest 1.0 T

Headless (no display), under a virtual X server with a 24-bit screen (the
default 8-bit one makes ParaView abort with "bad X server connection"):

    xvfb-run -a -s "-screen 0 1280x1024x24" pvpython render.py out/small.xdmf -o deposit.png

Reads the Xdmf3 sidecar (`.xdmf`) that `sim run` writes next to the HDF5
file; the contact lines need the frame's contacts (record.<phase>.contacts).
Units are the simulation's: L (mean grain diameter 0.6), T, M L T-2.
"""

import argparse
import os
import sys

from paraview.simple import (
    ColorBy,
    CreateView,
    ExtractBlock,
    GetColorTransferFunction,
    GetScalarBar,
    SaveScreenshot,
    Show,
    Text,
    Xdmf3ReaderT,
)


def mean_normal_force(chains, t):
    """The mean of the contacts' normal_force at time t (M L T-2)."""
    from paraview import servermanager
    from vtkmodules.util.numpy_support import vtk_to_numpy

    data = servermanager.Fetch(chains)
    it = data.NewIterator()
    it.InitTraversal()
    total, count = 0.0, 0
    while not it.IsDoneWithTraversal():
        array = it.GetCurrentDataObject().GetCellData().GetArray("normal_force")
        if array is not None:
            values = vtk_to_numpy(array)
            total, count = total + float(values.sum()), count + len(values)
        it.GoToNextItem()
    return total / max(count, 1)


def main(argv):
    p = argparse.ArgumentParser(description="A ParaView picture of one moment of a recorded run.")
    p.add_argument("sidecar", help="the run's Xdmf3 sidecar, FILE.xdmf")
    p.add_argument("-o", "--output", required=True, help="PNG to write")
    p.add_argument("--time", type=float, help="time since wall removal (T); default the last recorded")
    p.add_argument("--size", default="1600x600", help="picture size in pixels, WIDTHxHEIGHT (default 1600x600)")
    a = p.parse_args(argv)
    if not os.path.isfile(a.sidecar):
        sys.exit(f"render.py: {a.sidecar}: no such file (the sidecar sim run writes is FILE.xdmf)")
    try:
        width, height = (int(v) for v in a.size.lower().split("x"))
    except ValueError:
        sys.exit(f"render.py: --size {a.size}: expected WIDTHxHEIGHT in pixels, e.g. 1600x700")

    reader = Xdmf3ReaderT(FileName=[os.path.abspath(a.sidecar)])
    reader.UpdatePipelineInformation()
    times = list(reader.TimestepValues)
    if not times:
        sys.exit(f"render.py: {a.sidecar}: no time steps")
    t = times[-1] if a.time is None else min(times, key=lambda s: abs(s - a.time))

    # The sidecar's two temporal collections, in order: discs (points with
    # radius and velocity) and contacts (segments with normal_force).
    discs = ExtractBlock(Input=reader, Selectors=["/Root/Block0"])
    chains = ExtractBlock(Input=reader, Selectors=["/Root/Block1"])
    discs.UpdatePipeline(t)
    chains.UpdatePipeline(t)
    if discs.PointData.GetArray("radius") is None:
        sys.exit(f"render.py: {a.sidecar}: its first block has no radius array; not a sidecar of sim run?")
    if chains.CellData.GetArray("normal_force") is None or chains.GetDataInformation().GetNumberOfCells() == 0:
        print(f"render.py: no contacts recorded at t = {t:g}; drawing the discs alone", file=sys.stderr)
        chains = None

    view = CreateView("RenderView")
    view.ViewSize = [width, height]
    view.ViewTime = t
    view.Background = [0.8, 0.8, 0.8]  # light grey: resting discs are white
    try:
        view.UseColorPaletteForBackground = 0
    except AttributeError:
        pass
    view.OrientationAxesVisibility = 0
    view.InteractionMode = "2D"

    splats = Show(discs, view)
    splats.SetRepresentationType("Point Gaussian")
    splats.ShaderPreset = "Plain circle"
    splats.ScaleByArray = 1
    splats.UseScaleFunction = 0
    splats.SetScaleArray = ["POINTS", "radius"]
    splats.GaussianRadius = 1.0
    ColorBy(splats, ("POINTS", "velocity", "Magnitude"))  # the speed |v|
    speed_lut = GetColorTransferFunction("velocity")
    speed_lut.ApplyPreset("Blues", True)
    speed_lut.InvertTransferFunction()
    speed_lut.RescaleTransferFunction(0.0, max(discs.PointData["velocity"].GetRange(-1)[1], 1e-12))
    splats.SetScalarBarVisibility(view, True)
    bars = [(speed_lut, "disc speed (L/T)", [0.08, 0.04])]

    if chains is not None:
        lines = Show(chains, view)
        lines.SetRepresentationType("Wireframe")
        lines.LineWidth = 3.0
        lines.Position = [0.0, 0.0, 0.01]  # in front of the splats
        ColorBy(lines, ("CELLS", "normal_force"))
        force_lut = GetColorTransferFunction("normal_force")
        force_lut.ApplyPreset("Inferno (matplotlib)", True)
        force_lut.InvertTransferFunction()
        # Colours run from 0 to 3 x the mean normal force, as `analyze
        # snapshot --contacts` draws them: one collision does not wash out
        # the chains of the pile.
        cap = 3.0 * mean_normal_force(chains, t)
        print(f"render.py: normal-force colours 0 to {cap:.6g} (3 x mean)", flush=True)
        force_lut.RescaleTransferFunction(0.0, max(cap, 1e-12))
        lines.SetScalarBarVisibility(view, True)
        bars.append((force_lut, "normal force F_n (M L/T^2), to 3 x mean", [0.58, 0.04]))

    for lut, title, position in bars:
        sb = GetScalarBar(lut, view)
        sb.Title = title
        sb.ComponentTitle = ""
        sb.TitleColor = [0, 0, 0]
        sb.LabelColor = [0, 0, 0]
        sb.TitleFontSize = 18
        sb.LabelFontSize = 16
        sb.Orientation = "Horizontal"
        sb.WindowLocation = "Any Location"
        sb.ScalarBarLength = 0.3
        sb.Position = position
        sb.RangeLabelFormat = "%.3g"

    stamp = Text(Text=f"t = {t:.3f} T")
    label = Show(stamp, view)
    label.WindowLocation = "Upper Left Corner"
    label.Color = [0.0, 0.0, 0.0]
    label.FontSize = 20

    # Frame the grains: the camera looks down z at the pile's centre, the
    # parallel scale (half the visible height) fitting width and height,
    # with room below for the colour bars.
    (x0, x1, y0, y1, _, _) = discs.GetDataInformation().GetBounds()
    r_max = discs.PointData["radius"].GetRange()[1]
    x0, x1, y0, y1 = x0 - r_max, x1 + r_max, y0 - r_max, y1 + r_max
    cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
    half_height = 1.08 * max(0.5 * (y1 - y0), 0.5 * (x1 - x0) * height / width)
    view.CameraPosition = [cx, cy - 0.12 * half_height, 100.0]
    view.CameraFocalPoint = [cx, cy - 0.12 * half_height, 0.0]
    view.CameraViewUp = [0.0, 1.0, 0.0]
    view.CameraParallelProjection = 1
    view.CameraParallelScale = 1.2 * half_height
    SaveScreenshot(a.output, view, ImageResolution=[width, height], TransparentBackground=0)
    print(f"render.py: wrote {a.output} (t = {t:.6g} T, {width}x{height})", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
