"""Ground reaction force filtering (thesis section 5.6.4, Table 5.3).

The cut-off frequency of each force component is where its Welch power spectrum first decays
to zero; the % of the signal's power below the cut-off is reported; the force is then filtered
with a zero-lag 8th-order low-pass Butterworth filter.

Choices stated:

- "Decays to zero": the first frequency above the spectrum's peak at which the Welch PSD falls
  below ``zero_fraction`` (default 1e-4) of its maximum — on a visual plot of the PSD that is the
  zero line. If the PSD never falls that low (noise floor), ``fallback_hz`` is used and the
  result says so.
- Welch: Hann window, segments of ``nperseg`` = min(256, n) samples, 50% overlap, no
  detrending (the contact pulse's low-frequency content is signal, not offset).
- The spectrum is taken over the contact window the caller gives (front foot contact minus
  0.05 s to the end of the record) so that the long unloaded stretches do not dilute it.
- "8th order, zero lag": a 4th-order Butterworth run forwards and backwards
  (``scipy.signal.sosfiltfilt``), i.e. 8th order in total, with Winter's correction so that
  the double pass is −3 dB at the cut-off: the design frequency is f_c / 0.802
  ((√2 − 1)^(1/8) = 0.802).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal

ZERO_FRACTION = 1e-4
_PASSES_CORRECTION = (2 ** 0.5 - 1) ** (1 / 8)  # Winter (2009): 4th order, two passes


@dataclass
class Cutoff:
    """Result of the spectral analysis of one force component."""

    cutoff_hz: float
    signal_below_percent: float
    from_fallback: bool
    freqs: np.ndarray
    psd: np.ndarray


def welch_cutoff(x: np.ndarray, fs: float, zero_fraction: float = ZERO_FRACTION,
                 fallback_hz: float = 80.0, nperseg: int = 256) -> Cutoff:
    """Cut-off (Hz) where the Welch PSD of ``x`` (n,) sampled at ``fs`` Hz first decays to zero."""
    x = np.asarray(x, dtype=float)
    nps = int(min(nperseg, x.size))
    f, p = signal.welch(x, fs=fs, window="hann", nperseg=nps, detrend=False)
    peak = int(np.argmax(p))
    below = np.flatnonzero(p[peak:] <= zero_fraction * p[peak])
    if below.size:
        fc = float(f[peak + below[0]])
        fb = False
    else:
        fc = float(min(fallback_hz, 0.45 * fs))
        fb = True
    total = np.trapezoid(p, f)
    keep = f <= fc
    part = np.trapezoid(p[keep], f[keep]) if keep.sum() > 1 else 0.0
    pct = 100.0 * part / total if total > 0 else 100.0
    return Cutoff(cutoff_hz=fc, signal_below_percent=float(pct), from_fallback=fb, freqs=f, psd=p)


def butter_zero_lag(x: np.ndarray, fs: float, cutoff_hz: float) -> np.ndarray:
    """Zero-lag 8th-order (4th order × 2 passes) low-pass Butterworth of ``x`` (n,) or (n, k)."""
    wn = cutoff_hz / _PASSES_CORRECTION / (0.5 * fs)
    if not 0 < wn < 1:
        raise ValueError(f"cut-off {cutoff_hz} Hz is not below the Nyquist frequency {fs / 2} Hz")
    sos = signal.butter(4, wn, btype="low", output="sos")
    return signal.sosfiltfilt(sos, np.asarray(x, dtype=float), axis=0)
