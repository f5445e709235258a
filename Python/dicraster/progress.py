"""A progress bar: tqdm (Debian's python3-tqdm) when installed, a plain text bar otherwise."""
import sys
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
