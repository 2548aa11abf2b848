#!/usr/bin/env python3
"""Opens a short job's results.xdmf with ParaView's own XDMF 3 reader and checks what it draws.

usage: check_xdmf_reader.py BLENDSIM OUT_DIR
Runs `BLENDSIM run paddle.yaml --out OUT_DIR` (eight grains, a paddle mesh wall turning about z
at 100 rpm, a snapshot every 0.05 s to 0.2 s), then re-runs itself under pvpython, whose
vtkXdmf3Reader (ParaView's "XDMF Reader" for XDMF 3) reads OUT_DIR/results.xdmf. Checks the
time steps (exactly the nominal 0, 0.05, ..., 0.2 s), and at each: the particles block has 8 points with
radius_m and angular_velocity_rad_s, the vessel block has the paddle's 2 triangles on 4 points, and those
points are the STL's corners turned by 2 pi (100 / 60) t about z at the state's engine time t (the
snapshot grid's engine_time_s Information, within a time step of the nominal time), computed here
from the spec, not read from the HDF5 file. Exits 77 (skipped) without pvpython (Debian packages paraview, python3-paraview:
scripts/install-deps.sh --paraview).
"""
import math
import os
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.abspath(__file__))
RPM = 100.0
TIMES = [0.0, 0.05, 0.1, 0.15, 0.2]
CORNERS = [(-0.03, -0.01, -0.005), (0.03, -0.01, -0.005), (0.03, 0.01, -0.005),
           (-0.03, 0.01, -0.005)]  # paddle.stl


def inside_pvpython(xdmf):
    from vtkmodules.vtkIOXdmf3 import vtkXdmf3Reader
    from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as sddp

    reader = vtkXdmf3Reader()
    reader.SetFileName(xdmf)
    reader.UpdateInformation()
    times = list(reader.GetOutputInformation(0).Get(sddp.TIME_STEPS()) or [])
    if len(times) != len(TIMES) or any(abs(a - b) > 1e-12 for a, b in zip(times, TIMES)):
        sys.exit("time steps %s, expected %s" % (times, TIMES))
    # The engine's time of each snapshot's state, which the poses belong to.
    engine = {}
    for grid in ET.parse(xdmf).getroot().iter("Grid"):
        time, info = grid.find("Time"), grid.find("Information[@Name='engine_time_s']")
        if time is not None and info is not None:
            engine[float(time.get("Value"))] = float(info.get("Value"))
    nominal = sorted(engine)
    if len(nominal) != len(TIMES) or any(abs(a - b) > 1e-12 for a, b in zip(nominal, TIMES)) \
            or any(abs(engine[t] - t) > 1e-4 for t in nominal):
        sys.exit("engine times %s for the time steps %s" % (engine, TIMES))
    for t in times:
        reader.UpdateTimeStep(t)
        # One block per top-level grid, in the file's order (the reader sets no block names).
        data = reader.GetOutputDataObject(0)
        if not data.IsA("vtkMultiBlockDataSet") or data.GetNumberOfBlocks() != 2:
            sys.exit("t=%g: expected two blocks, particles and vessel: %s" % (t, data))
        particles, vessel = data.GetBlock(0), data.GetBlock(1)
        radius = particles.GetPointData().GetArray("radius_m")
        omega = particles.GetPointData().GetArray("angular_velocity_rad_s")
        if particles.GetNumberOfPoints() != 8 or radius is None or omega is None:
            sys.exit("t=%g: %d particles, radius_m %s, angular_velocity_rad_s %s" %
                     (t, particles.GetNumberOfPoints(), radius, omega))
        if vessel.GetNumberOfCells() != 2 or vessel.GetNumberOfPoints() != 4:
            sys.exit("t=%g: vessel of %d cells on %d points, expected 2 on 4" %
                     (t, vessel.GetNumberOfCells(), vessel.GetNumberOfPoints()))
        angle = 2 * math.pi * RPM / 60 * engine[min(nominal, key=lambda n: abs(n - t))]
        c, s = math.cos(angle), math.sin(angle)
        worst = 0.0
        for x, y, z in CORNERS:
            want = (c * x - s * y, s * x + c * y, z)
            worst = max(worst, min(max(abs(a - b) for a, b in zip(vessel.GetPoint(i), want))
                                   for i in range(4)))
        if worst > 1e-9:
            sys.exit("t=%g: the paddle is %.3g m off its pose at %.1f degrees" %
                     (t, worst, math.degrees(angle)))
        print("t=%-5g 8 particles; paddle: 2 cells, 4 points, at %5.1f degrees (%.2g m off)" %
              (t, math.degrees(angle) % 360, worst))
    print("ParaView's XDMF 3 reader read %d time steps" % len(times))


def main():
    if len(sys.argv) == 3 and sys.argv[1] == "--inside":
        inside_pvpython(sys.argv[2])
        return
    blendsim, out = sys.argv[1:3]
    pvpython = shutil.which("pvpython")
    if not pvpython:
        print("pvpython not found: skipped (scripts/install-deps.sh --paraview)")
        sys.exit(77)
    shutil.rmtree(out, ignore_errors=True)
    subprocess.run([blendsim, "run", os.path.join(HERE, "paddle.yaml"), "--out", out],
                   check=True, stdout=subprocess.DEVNULL)
    env = dict(os.environ, DISPLAY="")
    r = subprocess.run([pvpython, "--force-offscreen-rendering", os.path.abspath(__file__),
                        "--inside", os.path.join(out, "results.xdmf")], env=env)
    sys.exit(r.returncode)


if __name__ == "__main__":
    main()
