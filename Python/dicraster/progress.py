"""A progress bar: tqdm (Debian's python3-tqdm) when installed, a plain text bar otherwise; and
the deferred Ctrl-C of a render (InterruptGuard)."""
import signal
import sys
import threading
import time


class TextBar:
    """Minimal stand-in for tqdm: `desc [#####.....] n/total`, redrawn in place on a terminal,
    one line per 10 % otherwise (logs and ctest output stay short)."""

    def __init__(self, total, desc="", file=None, width=30):
        self.total, self.desc, self.n, self.width = max(int(total), 0), desc, 0, width
        self.file = file or sys.stderr
        self.tty = hasattr(self.file, "isatty") and self.file.isatty()
        self.start = time.monotonic()
        self._last_decile = -1
        self._draw()

    def update(self, n=1):
        self.n = min(self.n + n, self.total) if self.total else self.n + n
        self._draw()

    def set_postfix_str(self, text):
        self.postfix = text

    def _draw(self, final=False):
        frac = self.n / self.total if self.total else 1.0
        decile = int(frac * 10)
        if not self.tty and not final and decile == self._last_decile:
            return
        self._last_decile = decile
        filled = int(round(frac * self.width))
        line = (f"{self.desc}: [{'#' * filled}{'.' * (self.width - filled)}] "
                f"{self.n}/{self.total} {time.monotonic() - self.start:.1f}s")
        self.file.write(("\r" + line) if self.tty else (line + "\n"))
        self.file.flush()

    def close(self):
        if self.tty:
            self.file.write("\n")
            self.file.flush()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class NoBar:
    def update(self, n=1):
        pass

    def set_postfix_str(self, text):
        pass

    def close(self):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        pass


def progress_bar(total, desc="rendering", enabled=True, file=None):
    """A context-manager bar with update(n) and close(); `enabled=False` gives a silent one."""
    if not enabled:
        return NoBar()
    try:
        from tqdm import tqdm
    except ImportError:
        return TextBar(total, desc, file=file)
    return tqdm(total=total, desc=desc, unit="image", file=file or sys.stderr,
                dynamic_ncols=True)


class Interrupted(KeyboardInterrupt):
    """A render stopped by SIGINT (Ctrl-C) or SIGTERM; `signum` says which. Everything finished
    before it is complete on disk (and recorded); nothing half-written is left."""

    def __init__(self, signum, message):
        super().__init__(message)
        self.signum = signum


class InterruptGuard:
    """Defers SIGINT and SIGTERM while a render runs, so that no file is left half-written.

    The first signal only sets `requested`. The render polls it: between tiles (through the
    filter's ProgressEvent, whose observer aborts the filter: Core stops at its next tile) and
    after each file, then raises Interrupted (check()). A second signal raises
    KeyboardInterrupt at once (a user who insists). Installed only in the main thread and only
    over Python's default handlers, so an application's own handlers are left alone."""

    SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self):
        self.requested = None
        self._saved = {}

    def _handler(self, signum, frame):
        if self.requested is not None:
            self._restore()
            raise KeyboardInterrupt
        self.requested = signum

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            for signum in self.SIGNALS:
                current = signal.getsignal(signum)
                if current in (signal.default_int_handler, signal.SIG_DFL):
                    self._saved[signum] = current
                    signal.signal(signum, self._handler)
        return self

    def _restore(self):
        for signum, handler in self._saved.items():
            signal.signal(signum, handler)
        self._saved = {}

    def __exit__(self, *exc):
        self._restore()

    def watch(self, algorithm):
        """Aborts `algorithm` (AbortExecuteOn) at its next progress event after a signal."""
        def observer(obj, event):
            if self.requested is not None:
                obj.AbortExecuteOn()
        return algorithm.AddObserver("ProgressEvent", observer)

    def check(self, done=""):
        if self.requested is not None:
            name = signal.Signals(self.requested).name
            raise Interrupted(self.requested, f"interrupted by {name}" + (f"; {done}" if done
                                                                          else ""))
