"""ParaView macro: start the DIC cameras from the current render view's camera.

Install once with Macros > Import new macro... (this file); it then is a toolbar button. Navigate
the render view showing the mesh until it looks the way camera 0 should see it, select the "DIC
Camera Images" filter (or have only one in the pipeline) and press the button: the filter's Pose
Mode becomes "View Camera" with the view's position, focal point, view up and view angle, and the
filter re-renders. Use View Angle stays as it is: off keeps the lens (Focal Length), on takes the
focal length from the view's angle so that the image frames what the view shows. In a stereo rig
the view's camera is the rig's centre line (Stereo Symmetric) or camera 0.

The same in the Python shell or a pvpython script:

    cam = GetActiveCamera()
    f = FindSource("DICCameraImages1")
    f.PoseMode = "View Camera"
    f.CameraPosition, f.CameraFocalPoint = cam.GetPosition(), cam.GetFocalPoint()
    f.CameraViewUp, f.CameraViewAngle = cam.GetViewUp(), cam.GetViewAngle()
"""
from paraview import servermanager
from paraview.simple import GetActiveCamera, GetActiveSource, GetSources, Render


def dic_camera_images():
    """The active source if it is a DIC Camera Images filter, else the only one there is."""
    active = GetActiveSource()
    if active is not None and active.GetXMLName() == "DICCameraImages":
        return active
    found = [p for p in GetSources().values() if p.GetXMLName() == "DICCameraImages"]
    if len(found) != 1:
        raise RuntimeError("select the DIC Camera Images filter to set (found %d)" % len(found))
    return found[0]


def copy_view_camera(images=None, camera=None, use_view_angle=None):
    """Sets a DIC Camera Images proxy's camera 0 to a render view's camera (a vtkCamera);
    use_view_angle True/False also sets Use View Angle (None leaves it)."""
    images = images or dic_camera_images()
    camera = camera or GetActiveCamera()
    images.PoseMode = "View Camera"
    images.CameraPosition = list(camera.GetPosition())
    images.CameraFocalPoint = list(camera.GetFocalPoint())
    images.CameraViewUp = list(camera.GetViewUp())
    images.CameraViewAngle = camera.GetViewAngle()
    if use_view_angle is not None:
        images.UseViewAngle = 1 if use_view_angle else 0
    return images


# Run as a macro (or a script), not when imported (render_stereo.py, the tests).
if __name__ != "dic_camera_from_view" and servermanager.ActiveConnection is not None:
    copy_view_camera()
    Render()
