"""VTK reports errors through vtkErrorMacro (a message on stderr) and carries on; these helpers
turn them into Python exceptions so that scripts and the command line fail with the message."""
import warnings

from vtkmodules.util.misc import calldata_type
from vtkmodules.vtkCommonCore import VTK_STRING, vtkCommand


class VTKError(RuntimeError):
    """An error a VTK object reported through vtkErrorMacro."""


class VTKWarning(UserWarning):
    """A warning a VTK object reported through vtkWarningMacro."""


def silence_vtk_output():
    """Stops VTK printing errors and warnings of objects nobody observes (parsers, executives)
    to stderr, in its multi-line log format; the command line reports the observed ones itself.
    Returns the vtkStringOutputWindow that now collects them."""
    from vtkmodules.vtkCommonCore import vtkLogger, vtkOutputWindow, vtkStringOutputWindow

    vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_OFF)
    window = vtkStringOutputWindow()
    vtkOutputWindow.SetInstance(window)
    return window


class ErrorCollector:
    """Observes ErrorEvent on VTK objects (an observed object no longer prints the message) and
    keeps the messages; raise_if_any() turns the first one into a VTKError."""

    def __init__(self, *objects):
        self.messages = []
        self._observed = []
        for obj in objects:
            self.watch(obj)

    def watch(self, obj):
        if obj is not None:
            self._observed.append((obj, obj.AddObserver(vtkCommand.ErrorEvent, self._on_error)))
            self._observed.append((obj, obj.AddObserver(vtkCommand.WarningEvent,
                                                        self._on_warning)))
        return obj

    @calldata_type(VTK_STRING)
    def _on_error(self, obj, event, message):
        self.messages.append(_tidy(message))

    @calldata_type(VTK_STRING)
    def _on_warning(self, obj, event, message):
        # Python's warnings: shown once per message by default, filterable, and the command line
        # prints them as one line each.
        warnings.warn(_tidy(message), VTKWarning, stacklevel=2)

    def clear(self):
        self.messages.clear()

    def raise_if_any(self, context=""):
        if self.messages:
            text = self.messages[0]
            if len(self.messages) > 1:
                text += f" (and {len(self.messages) - 1} more errors)"
            raise VTKError(f"{context}: {text}" if context else text)

    def close(self):
        for obj, tag in self._observed:
            obj.RemoveObserver(tag)
        self._observed.clear()


def _tidy(message):
    """vtkErrorMacro messages read "ERROR: In file.cxx, line N\\nvtkClass (0x...): text"; keep the
    text (what the user can act on), on one line."""
    if isinstance(message, bytes):
        message = message.decode("utf-8", "replace")
    text = str(message).strip()
    lines = [line.strip() for line in text.splitlines() if line.strip()]
    if lines and lines[0].startswith("ERROR: In ") and len(lines) > 1:
        lines = lines[1:]
    if lines and "): " in lines[0] and lines[0].startswith("vtk"):
        lines[0] = lines[0].split("): ", 1)[1]
    return " ".join(lines)
