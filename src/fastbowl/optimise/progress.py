"""A progress bar (best score, evaluations/s, ETA) on stderr — only when stderr is a terminal."""

from __future__ import annotations

import sys


class Progress:
    """Wraps tqdm; does nothing when disabled or when stderr is not a TTY (logs, CI, pipes)."""

    def __init__(self, total: int | None, initial: int, method: str, enabled: bool | None = None):
        if enabled is None:
            enabled = bool(getattr(sys.stderr, "isatty", lambda: False)())
        self.bar = None
        if enabled:
            from tqdm import tqdm

            self.bar = tqdm(
                total=total, initial=initial, unit="eval", desc=f"fastbowl {method}", file=sys.stderr,
                dynamic_ncols=True, smoothing=0.1,
            )

    def update(self, n: int, best: float, extra=None):
        """Advance by n evaluations; ``extra`` is a callable returning more fields to show."""
        if self.bar is None:
            return
        post = {"best": f"{best:.6g}"}
        for k, v in (extra() if extra else {}).items():
            post[k] = f"{v:.3g}" if isinstance(v, float) else v
        self.bar.set_postfix(post, refresh=False)
        self.bar.update(n)

    def close(self):
        if self.bar is not None:
            self.bar.close()
