"""Loads sail_render's VTK files in ParaView (run by vtk_test.py --paraview through
`xvfb-run pvbatch`): reads the .pvd collection and the mode .vtu, renders each (Warp By Vector
with the recorded exaggeration, coloured by displacement Z) to a PNG, and writes what it read
(timesteps, sizes, the last step's displacement and srp_pressure, the mode's displacement) and
how much of each picture the sail covers to a JSON report, which vtk_test.py checks.

usage: pvbatch paraview_check.py RUN.pvd MODE.vtu PNG_PREFIX REPORT.json"""
import json
import sys

import numpy as np
from paraview import servermanager
from paraview.simple import (ColorBy, GetActiveViewOrCreate, GetAnimationScene, GetParaViewVersion,
                             Hide, OpenDataFile, ResetCamera, SaveScreenshot, Show, WarpByVector)
from paraview.vtk.numpy_interface import dataset_adapter as dsa
from vtkmodules.vtkIOImage import vtkPNGReader
from vtkmodules.util.numpy_support import vtk_to_numpy


def fetch(source):
    data = servermanager.Fetch(source)
    if data.IsA("vtkMultiBlockDataSet"):
        data = data.GetBlock(0)
    return dsa.WrapDataObject(data)


def picture(source, exaggeration, png, view):
    warp = WarpByVector(Input=source)
    warp.Vectors = ["POINTS", "displacement"]
    warp.ScaleFactor = exaggeration
    shown = Show(warp, view)
    ColorBy(shown, ("POINTS", "displacement", "Z"))
    view.CameraPosition = [180.0, -260.0, 190.0]
    view.CameraFocalPoint = [0.0, 0.0, 0.0]
    view.CameraViewUp = [0.0, 0.0, 1.0]
    ResetCamera(view)
    view.GetActiveCamera().Dolly(1.6)
    SaveScreenshot(png, view, ImageResolution=[800, 600])
    Hide(warp, view)
    reader = vtkPNGReader()
    reader.SetFileName(png)
    reader.Update()
    img = reader.GetOutput()
    w, h, _ = img.GetDimensions()
    px = vtk_to_numpy(img.GetPointData().GetScalars()).reshape(h, w, -1)[:, :, :3].astype(int)
    background = px[2, 2]
    return float((np.abs(px - background).sum(axis=2) > 30).mean())


def main():
    pvd, mode_vtu, prefix, report = sys.argv[1:5]
    view = GetActiveViewOrCreate("RenderView")
    view.ViewSize = [800, 600]
    view.OrientationAxesVisibility = 0
    run = OpenDataFile(pvd)
    times = [float(t) for t in run.TimestepValues]
    scene = GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    scene.AnimationTime = times[-1]
    run.UpdatePipeline(times[-1])
    last = fetch(run)
    got_time = float(last.FieldData["time"][0])
    exaggeration = float(last.FieldData["exaggeration"][0])
    version = GetParaViewVersion()
    out = {"version": f"{version.major}.{version.minor}", "times": times,
           "time_of_last": got_time, "points": int(last.GetNumberOfPoints()),
           "cells": int(last.GetNumberOfCells()),
           "last_displacement": np.asarray(last.PointData["displacement"]).tolist(),
           "last_srp_pressure": np.asarray(last.CellData["srp_pressure"]).tolist()}
    out["run_cover"] = picture(run, exaggeration, prefix + "_run.png", view)
    mode = OpenDataFile(mode_vtu)
    m = fetch(mode)
    out["mode_displacement"] = np.asarray(m.PointData["displacement"]).tolist()
    out["mode_cover"] = picture(mode, float(m.FieldData["exaggeration"][0]),
                                prefix + "_mode.png", view)
    with open(report, "w") as f:
        json.dump(out, f)
    print(f"ParaView {out['version']}: {len(times)} timesteps, last at {got_time} s; "
          f"pictures {prefix}_run.png, {prefix}_mode.png")
    if abs(got_time - times[-1]) > 1e-9:
        print("FAIL: the fetched piece is not the last timestep")
        sys.exit(1)


main()
