"""A progress bar for long work: a widget in a notebook, a line on a terminal, none elsewhere.

The decision is made from an estimate of the work, not from a clock, so that a notebook shows the
same outputs on every machine (nbval compares them): a bar appears only for work estimated above
``threshold`` seconds on a laptop, as a widget inside a Jupyter kernel, or as one self-rewriting
line on the standard error of an interactive terminal (a script or the command line). Tests, CI
and redirected output (not a terminal) get none.
"""
from __future__ import annotations

import sys

__all__ = ["Progress", "in_notebook"]


def in_notebook() -> bool:
    """True inside a Jupyter kernel (where a widget can be displayed)."""
    try:
        from IPython import get_ipython
    except ImportError:
        return False
    shell = get_ipython()
    return shell is not None and getattr(shell, "kernel", None) is not None


class Progress:
    """``with Progress(total, "sweep", show=...) as p: p.update(done)``.

    ``show``: True (a widget), False, or None for automatic: for work estimated above
    ``threshold`` seconds, a widget in a notebook, else a text line on ``stream`` (default
    ``sys.stderr``) if it is an interactive terminal. ``stream`` given explicitly always gets
    the text line (when the estimate is above the threshold). Without a bar every call is a
    no-op.
    """

    def __init__(self, total: int, label: str, show: bool | None = None, estimate_s: float = 0.0,
                 threshold: float = 2.0, stream=None):
        self.total = max(int(total), 1)
        self.label = label
        self.bar = None
        self.stream = None
        self._shown = -1
        if show is None:
            long = estimate_s > threshold
            if long and in_notebook():
                show = True
            elif long and (stream is not None or _is_terminal(sys.stderr)):
                self.stream = stream if stream is not None else sys.stderr
                show = False
        if show:
            import ipywidgets as W
            from IPython.display import display
            self.bar = W.IntProgress(min=0, max=self.total, description=label,
                                     style={"description_width": "initial"})
            display(self.bar)
        self._write(0)

    def _write(self, done: int, end: str = "") -> None:
        if self.stream is None:
            return
        percent = int(100 * min(done, self.total) / self.total)
        if percent == self._shown and not end:
            return                                   # at most one line per per cent
        self._shown = percent
        filled = percent // 4
        self.stream.write(f"\r{self.label}: [{'#' * filled}{'.' * (25 - filled)}] {percent:3d} %{end}")
        self.stream.flush()

    def update(self, done: int) -> None:
        if self.bar is not None:
            self.bar.value = min(int(done), self.total)
        self._write(int(done))

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.bar_style = "success" if exc[0] is None else "danger"
            self.bar.value = self.total if exc[0] is None else self.bar.value
        if self.stream is not None:
            if exc[0] is None:
                self._write(self.total, end="\n")
            else:
                self.stream.write(" interrupted\n" if exc[0] is KeyboardInterrupt else " failed\n")
                self.stream.flush()
        return False


def _is_terminal(stream) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False
