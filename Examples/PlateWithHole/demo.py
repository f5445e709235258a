"""`make demo`: a stereo DIC sequence of a plate with a hole in tension (paper sec. 5.5, Table 8).

    . build/env.sh && /usr/bin/python3 Examples/PlateWithHole/demo.py --output build/demo

1. Writes the example mesh (dicraster.platehole: 70 x 42 mm plate, 6 mm hole, quad8 O-grid) with
   Kirsch's plane-stress displacement at 64 load steps as an Exodus II file.
2. Reads it back through the product surface (dicraster.read_mesh: reference points + DISP),
   adds planar texture coordinates and renders every frame through the paper's stereo rig
   (2464 x 2056, 3.45 um pixels, 50 mm lenses, 500 mm standoff, 20 deg stereo angle, SS = 2,
   Catmull-Rom) with a vtkDICSpeckleSource speckle of about 4.5 px at the image.
3. Writes, per camera and frame k, <cam>_<k>.tiff (8-bit) and the truth displacement_px as two
   32-bit float TIFFs <cam>_<k>_u.tiff and _v.tiff (pixels along image columns and rows, NaN off
   the specimen; Deflate-compressed, which the NaN background makes about 5x smaller); one
   OpenCV calibration YAML per camera and stereo.yaml for the rig (K1 D1 K2 D2 R T E F), the same
   rig as stereo_pyvale.csv (pyvale.calib.loadtxt's file, dicraster.calibration); and,
   with --subsets STEP, the ground truth at subset centres (dicraster.groundtruth) per camera.
   Single-channel float TIFF because every DIC code, OpenCV (imread IMREAD_UNCHANGED -> CV_32F),
   MATLAB and ImageJ read it, and float32 resolves 1e-7 px at these displacements; a 2-sample
   TIFF is read as grey + alpha by many tools, and .npy needs NumPy.
4. Prints the time taken and where the files are.

--scale F renders F times fewer pixels per axis with F times larger pixels (same field of view);
the tests use it to run this script in seconds.
"""
import argparse
import math
import os
import sys
import time

import numpy as np
from vtkmodules.util import numpy_support as ns
from vtkmodules.vtkCommonDataModel import vtkImageData
from vtkmodules.vtkIOImage import vtkTIFFWriter

import dicraster
from dicraster import calibration, groundtruth, platehole
from dicraster.images import temporary_name, to_grey_levels
from dicraster.readers import captured_stderr

PIXEL_MM, FOCAL_MM, STANDOFF_MM, STEREO_DEG = 0.00345, 50.0, 500.0, 20.0
SENSOR = (2464, 2056)
SPECKLE_PX = 4.5
TEXELS_PER_PIXEL = 2.0  # texels per pixel footprint: the SS = 2 sub-samples land on texels


def parse(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--output", default="dicraster-demo", help="output directory")
    p.add_argument("--frames", type=int, default=64, help="load steps (default 64)")
    p.add_argument("--element", choices=("quad8", "tri6"), default="quad8")
    p.add_argument("--subsampling", type=int, default=2, help="S (S^2 per pixel), default 2")
    p.add_argument("--scale", type=float, default=1.0,
                   help="sensor pixels per axis x F, pixel size / F (default 1)")
    p.add_argument("--subsets", type=int, default=0, metavar="STEP",
                   help="also write <cam>_subsets.npz, subset centres STEP px apart (0: off)")
    p.add_argument("--no-truth", action="store_true", help="skip the displacement_px TIFFs")
    p.add_argument("--threads", type=int, default=0, help="render threads (0: all cores)")
    return p.parse_args(argv)


def vtk_image(values, w, h):
    """A (w*h[, c]) NumPy array in VTK's image order as a vtkImageData (no flips)."""
    img = vtkImageData()
    img.SetDimensions(w, h, 1)
    arr = ns.numpy_to_vtk(np.ascontiguousarray(values), deep=1)
    arr.SetName("values")
    img.GetPointData().SetScalars(arr)
    return img


def write_tiff(path, values, w, h, deflate=False):
    """VTK's row order is the file's upright order, so the filter's arrays go out unflipped."""
    writer = vtkTIFFWriter()
    tmp = temporary_name(path)
    writer.SetFileName(tmp)
    writer.SetInputData(vtk_image(values, w, h))
    if deflate:
        writer.SetCompressionToDeflate()
    lines = []
    with captured_stderr(lines):  # libtiff warns that VTK's Deflate tag is the legacy one
        writer.Write()
    if writer.GetErrorCode() != 0 or not os.path.isfile(tmp):
        raise OSError(f"cannot write {path}: {lines}")
    os.replace(tmp, path)
    return path


def speckle_texture(plate, footprint_mm):
    """A square speckle texture spanning the plate's width (planar_texture_coordinates' unit
    square), TEXELS_PER_PIXEL texels per pixel footprint, speckles SPECKLE_PX pixels across."""
    texel_mm = footprint_mm / TEXELS_PER_PIXEL
    n = int(2 ** math.ceil(math.log2(max(plate.width, plate.height) / texel_mm)))
    source = dicraster.vtkDICSpeckleSource()
    source.SetDimensions(n, n)
    source.SetSpeckleDiameter(SPECKLE_PX * footprint_mm * n / max(plate.width, plate.height))
    source.SetSeed(20240531)
    source.Update()
    return source, n


def render(args, out):
    t_start = time.perf_counter()
    plate = platehole.PlateWithHole(frames=args.frames)
    exo = platehole.write_exodus(os.path.join(out, f"plate_with_hole_{args.element}.e"), plate,
                                 args.element)
    w, h = (max(8, int(round(s * args.scale))) for s in SENSOR)
    pixel = PIXEL_MM * SENSOR[0] / w
    cameras = dicraster.stereo_rig(STANDOFF_MM, STEREO_DEG, image_size=(w, h),
                                   focal_length_mm=FOCAL_MM, pixel_size_mm=pixel)
    names = [c.GetName() for c in cameras]
    texture, n_texels = speckle_texture(plate, STANDOFF_MM * pixel / FOCAL_MM)

    reader = dicraster.read_mesh(exo)
    mesh = dicraster.planar_texture_coordinates(reader)
    filt = dicraster.vtkDICRasterFilter()
    filt.SetInputConnection(0, mesh.GetOutputPort())
    filt.SetInputConnection(1, texture.GetOutputPort())
    filt.SetShadingToTexture()
    filt.SetTextureInterpolation(filt.CATMULL_ROM)
    filt.SetSubSampling(args.subsampling)
    filt.SetDisplacementArrayName(platehole.DISPLACEMENT)
    filt.SetOutputTruthArrays(not args.no_truth)
    filt.SetNumberOfThreads(args.threads)
    for cam in cameras:
        filt.AddCamera(cam)

    files = [exo]
    for cam, name in zip(cameras, names):
        path = os.path.join(out, f"{name}.yaml")
        if not cam.WriteOpenCVFile(path):
            raise RuntimeError(cam.GetLastError())
        files.append(path)
    files.append(groundtruth.write_stereo_calibration(os.path.join(out, "stereo.yaml"),
                                                      *cameras))
    files.append(calibration.write_pyvale_calibration(os.path.join(out, "stereo_pyvale.csv"),
                                                      *cameras))
    times = dicraster.readers.time_steps_of(filt)
    t_setup = time.perf_counter() - t_start
    t_render = t_write = 0.0
    for k, t in enumerate(times):
        t0 = time.perf_counter()
        filt.UpdateTimeStep(t)
        result = filt.GetOutputDataObject(0)
        t1 = time.perf_counter()
        t_render += t1 - t0
        for i, name in enumerate(names):
            pd = result.GetBlock(i).GetPointData()
            grey = to_grey_levels(ns.vtk_to_numpy(pd.GetArray("intensity")), 8, None, 255.0)
            files.append(write_tiff(os.path.join(out, f"{name}_{k:04d}.tiff"), grey, w, h))
            if not args.no_truth:
                d = ns.vtk_to_numpy(pd.GetArray("displacement_px")).astype(np.float32)
                for c, axis in enumerate("uv"):
                    files.append(write_tiff(os.path.join(out, f"{name}_{k:04d}_{axis}.tiff"),
                                            d[:, c], w, h, deflate=True))
        t_write += time.perf_counter() - t1
        if sys.stderr.isatty():
            print(f"\rframe {k + 1}/{len(times)}", end="", file=sys.stderr, flush=True)
    if sys.stderr.isatty():
        print(file=sys.stderr)

    t_subsets = 0.0
    if args.subsets > 0:
        t0 = time.perf_counter()
        for cam, name in zip(cameras, names):
            truth = groundtruth.sample_subsets(reader, cam,
                                               groundtruth.subset_centres(cam, args.subsets),
                                               platehole.DISPLACEMENT)
            files.append(groundtruth.write_subsets(os.path.join(out, f"{name}_subsets.npz"),
                                                   truth))
        t_subsets = time.perf_counter() - t0
    total = time.perf_counter() - t_start
    images = len(times) * len(cameras)
    return dict(files=files, images=images, w=w, h=h, texels=n_texels, total=total,
                setup=t_setup, render=t_render, write=t_write, subsets=t_subsets)


def main(argv=None):
    args = parse(argv)
    out = os.path.abspath(args.output)
    os.makedirs(out, exist_ok=True)
    r = render(args, out)
    mpx = r["w"] * r["h"] * r["images"] / 1e6
    size = sum(os.path.getsize(f) for f in r["files"]) / 2**20
    print(f"plate with a hole ({args.element}), {r['images'] // 2} frames x 2 cameras, "
          f"{r['w']} x {r['h']} px, SS = {args.subsampling}, texture {r['texels']}^2 texels")
    print(f"time: total {r['total']:.1f} s = set-up {r['setup']:.1f} s + render "
          f"{r['render']:.1f} s + writing {r['write']:.1f} s"
          + (f" + subset truth {r['subsets']:.1f} s" if r["subsets"] else ""))
    print(f"      {r['render'] / r['images']:.3f} s rendered per image"
          f"{' (with truth arrays)' if not args.no_truth else ''}, "
          f"{r['total'] / r['images']:.3f} s per image all in; "
          f"{mpx / r['render']:.1f} MPx/s rendering, {mpx / r['total']:.1f} MPx/s overall")
    print(f"files: {len(r['files'])} ({size:.0f} MiB) in {out}")
    print(f"  {os.path.basename(r['files'][0])}  cam0.yaml cam1.yaml stereo.yaml "
          "stereo_pyvale.csv  "
          f"cam<i>_<frame>.tiff" + ("  cam<i>_<frame>_u.tiff _v.tiff" if not args.no_truth
                                    else "") + ("  cam<i>_subsets.npz" if r["subsets"] else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
