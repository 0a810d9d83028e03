"""A progress bar for long work in a notebook, and none elsewhere (tests, scripts, CI).

The decision is made from an estimate of the work, not from a clock, so that a notebook shows the
same outputs on every machine (nbval compares them): a bar appears only inside a Jupyter kernel
and only for work estimated above ``threshold`` seconds on a laptop.
"""
from __future__ import annotations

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

    ``show``: True, False, or None for automatic (in a notebook, when ``estimate_s`` exceeds
    ``threshold`` seconds). Without a bar every call is a no-op.
    """

    def __init__(self, total: int, label: str, show: bool | None = None, estimate_s: float = 0.0,
                 threshold: float = 2.0):
        self.total = max(int(total), 1)
        self.bar = None
        if show is None:
            show = in_notebook() and estimate_s > threshold
        if show:
            import ipywidgets as W
            from IPython.display import display
            self.bar = W.IntProgress(min=0, max=self.total, description=label,
                                     style={"description_width": "initial"})
            display(self.bar)

    def update(self, done: int) -> None:
        if self.bar is not None:
            self.bar.value = min(int(done), self.total)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.bar_style = "success" if exc[0] is None else "danger"
            self.bar.value = self.total if exc[0] is None else self.bar.value
        return False
