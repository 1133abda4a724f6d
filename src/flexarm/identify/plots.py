"""The stabilisation diagram, for the engineer to check the automatic pole picking.

Model order against frequency, each pole marked by how it compares with the previous order
(:data:`flexarm.identify.poles.LABELS`), over the summed power spectral density of the three
scaled channels (Welch, :func:`scipy.signal.welch`); the picked modes are vertical lines.
Drawn as every flexarm figure is (:mod:`flexarm.plots`): on the caller's axes or a new figure,
returned, never saved here.
"""

from __future__ import annotations

import numpy as np
from scipy.signal import welch

from ..plots.common import arm_label, given_axes, new_figure, wrapped

__all__ = ["stabilisation_plot"]

_STYLE = {"new": ("x", "0.75", "new / unstable"), "frequency": (".", "C1", "stable frequency"),
          "frequency+damping": ("s", "C2", "frequency + damping"), "frequency+shape": ("^", "C4", "frequency + shape"),
          "stable": ("o", "C0", "stable (frequency, damping, shape)")}


def stabilisation_plot(identification, ax=None, *, arm=None):
    """The stabilisation diagram of a :class:`flexarm.identify.modal.ModalIdentification`.

    Parameters
    ----------
    identification : flexarm.identify.modal.ModalIdentification
    ax : matplotlib Axes, optional
        Default: a new figure.
    arm : ArmSpec or str, optional
        The arm the log is compared with, named in the title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if ax is None:
        ax = new_figure(9.0, 5.5).subplots()
    else:
        (ax,) = given_axes(ax, 1, "stabilisation_plot")
    diagram = identification.diagram
    real = diagram.realisation
    nyquist = 0.5 / real.dt
    for label, (marker, colour, text) in _STYLE.items():
        f = [p.frequency for poles, row in zip(real.poles, diagram.labels) for p, lab in zip(poles, row) if lab == label]
        n = [p.order for poles, row in zip(real.poles, diagram.labels) for p, lab in zip(poles, row) if lab == label]
        ax.scatter(f, n, marker=marker, s=14 if label == "stable" else 9, c=colour, label=text,
                   linewidths=0.7 if marker == "x" else 0)
    for k, m in enumerate(identification.modes):
        ax.axvline(m.frequency, color="C3", lw=0.8, alpha=0.7)
        ax.annotate(f"{k + 1}: {m.frequency:.4g} Hz", (m.frequency, real.orders[-1]), rotation=90, fontsize=7,
                    va="top", ha="right", color="C3")
    y = identification.log.angles
    k0 = int(round((identification.start - identification.log.t[0]) / identification.log.dt))
    y = y[k0:] - y[k0:].mean(axis=0)
    y = y / np.maximum(np.sqrt(np.mean(y**2, axis=0)), 1e-300)
    freq, psd = welch(y, fs=1.0 / real.dt, axis=0, nperseg=min(len(y), 4096))
    twin = ax.twinx()
    twin.semilogy(freq, psd.sum(axis=1), color="0.4", lw=0.7)
    twin.set_ylabel("PSD of the scaled channels [1/Hz]")
    ax.set_xlim(0.0, nyquist)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("model order")
    where = arm_label(arm)
    ax.set_title(wrapped(f"{where + ': ' if where else ''}stabilisation diagram of {identification.log.source}: "
                         f"SSI-cov, {real.block_rows} block rows, {identification.kind} ({1.0 / real.dt:.4g} Hz)", 90),
                 fontsize=10)
    ax.legend(loc="lower right", fontsize=7)
    ax.set_zorder(twin.get_zorder() + 1)
    ax.patch.set_visible(False)
    return ax.figure
