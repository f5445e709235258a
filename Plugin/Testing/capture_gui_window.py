"""A picture of the whole ParaView window with "DIC Camera Images" applied (for documentation).

    . build/env.sh
    DICRASTER_GUI_PLUGIN=... DICRASTER_GUI_DATA=Examples/ParaView/data DICRASTER_GUI_OUT=build \
        xvfb-run -a -s "-screen 0 1280x1024x24" /usr/bin/python3 Plugin/Testing/capture_gui_window.py

Starts the client with gui_screenshot.py (or the script DICRASTER_GUI_SCRIPT names, e.g.
gui_rig_layout.py for the ready layout) left running (DICRASTER_GUI_STAY), waits for the script's
verdict, lets the client repaint (a --script runs before the window is painted, so the script
cannot photograph its own window), grabs the X screen through Xlib (ctypes; no ImageMagick or xwd
needed) into $DICRASTER_GUI_OUT/gui_window.png (or DICRASTER_GUI_WINDOW), cropped to the client's
window (the screen around it is black), and stops the client it started. Exit status: the
script's verdict.
"""
import ctypes
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))


class XImage(ctypes.Structure):
    _fields_ = [("width", ctypes.c_int), ("height", ctypes.c_int), ("xoffset", ctypes.c_int),
                ("format", ctypes.c_int), ("data", ctypes.POINTER(ctypes.c_ubyte)),
                ("byte_order", ctypes.c_int), ("bitmap_unit", ctypes.c_int),
                ("bitmap_bit_order", ctypes.c_int), ("bitmap_pad", ctypes.c_int),
                ("depth", ctypes.c_int), ("bytes_per_line", ctypes.c_int),
                ("bits_per_pixel", ctypes.c_int), ("red_mask", ctypes.c_ulong),
                ("green_mask", ctypes.c_ulong), ("blue_mask", ctypes.c_ulong)]

def grab(path):
    """The X root window as an RGB PNG."""
    import numpy as np
    from vtkmodules.vtkCommonDataModel import vtkImageData
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkIOImage import vtkPNGWriter
    x = ctypes.cdll.LoadLibrary("libX11.so.6")
    x.XOpenDisplay.restype = ctypes.c_void_p
    x.XDefaultRootWindow.restype = ctypes.c_ulong
    x.XDefaultRootWindow.argtypes = [ctypes.c_void_p]
    x.XGetImage.restype = ctypes.POINTER(XImage)
    x.XGetImage.argtypes = [ctypes.c_void_p, ctypes.c_ulong, ctypes.c_int, ctypes.c_int,
                            ctypes.c_uint, ctypes.c_uint, ctypes.c_ulong, ctypes.c_int]
    x.XDisplayWidth.argtypes = x.XDisplayHeight.argtypes = [ctypes.c_void_p, ctypes.c_int]
    dpy = x.XOpenDisplay(None)
    if not dpy:
        raise RuntimeError("cannot open the X display")
    w, h = x.XDisplayWidth(dpy, 0), x.XDisplayHeight(dpy, 0)
    img = x.XGetImage(dpy, x.XDefaultRootWindow(dpy), 0, 0, w, h, 0xFFFFFFFF, 2).contents
    assert img.bits_per_pixel == 32, img.bits_per_pixel
    buf = np.ctypeslib.as_array(img.data, shape=(h * img.bytes_per_line,))
    bgra = buf.reshape(h, img.bytes_per_line // 4, 4)[:, :w]
    rgb = np.ascontiguousarray(bgra[::-1, :, [2, 1, 0]])
    lit = np.nonzero(rgb.max(axis=2).max(axis=1))[0], np.nonzero(rgb.max(axis=2).max(axis=0))[0]
    if lit[0].size and lit[1].size:  # crop to the window
        rgb = np.ascontiguousarray(rgb[lit[0][0]:lit[0][-1] + 1, lit[1][0]:lit[1][-1] + 1])
        h, w = rgb.shape[:2]
    image = vtkImageData(); image.SetDimensions(w, h, 1)
    image.GetPointData().SetScalars(numpy_to_vtk(rgb.reshape(-1, 3), deep=True))
    wr = vtkPNGWriter(); wr.SetFileName(path); wr.SetInputData(image); wr.Write()

def main():
    out = os.environ["DICRASTER_GUI_OUT"]
    result = os.path.join(out, "gui_result.txt")
    if os.path.exists(result):
        os.remove(result)
    env = dict(os.environ, DICRASTER_GUI_STAY="1")
    script = "--script=" + os.path.join(
        HERE, os.environ.get("DICRASTER_GUI_SCRIPT", "gui_screenshot.py"))
    window = os.path.join(out, os.environ.get("DICRASTER_GUI_WINDOW", "gui_window.png"))
    client = subprocess.Popen(["paraview", "--dr", script],
                              env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    verdict = None
    try:
        for _ in range(int(os.environ.get("DICRASTER_GUI_WAIT", "120"))):
            if os.path.exists(result):
                lines = open(result).read().split()
                if "PASS" in lines or "FAIL" in lines:
                    verdict = "PASS" if "PASS" in lines else "FAIL"
                    break
            time.sleep(1)
        time.sleep(5)  # let the client repaint after the script
        grab(window)
    finally:
        client.terminate()
        client.wait(timeout=30)
    print(verdict, window)
    return 0 if verdict == "PASS" else 1


if __name__ == "__main__":
    sys.exit(main())
