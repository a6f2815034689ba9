"""ERA by python-control: a second, independent implementation of the eigensystem realisation to check ours against.

``control.eigensys_realization(YY, r, m, n, dt)`` (python-control >= 0.10; Juang & Pappa 1985) realises a
discrete-time state-space model from Markov parameters YY (outputs x inputs x samples), keeping sample 0 as the
feed-through D and building its Hankel matrices from samples 1, 2, .... A free-decay record y_0, y_1, ... of one
initial condition is the impulse response of a single-input system whose Markov parameters are y_k = C A^k x_0, so
it is handed over as YY[:, 0, k + 1] = y_k (with a zero D); the model's poles are then those of the record.
Modes, amplitudes and quality indicators are formed from the poles as for every method here
(``ident.modal_estimates.build_identification_result``), so the two ERA implementations share only that last step.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from ident.errors import IdentificationError
from ident.modal_estimates import IdentificationMethod, IdentificationResult, build_identification_result
from ident.signal_checks import as_signal_matrix, check_positive_integer, check_sampling_interval


@dataclass(frozen=True)
class ControlEraParameters:
    """Settings of :func:`control_era`: model ``order`` (discrete poles, conjugates counted separately), Hankel
    ``n_block_rows`` (None: the smallest of 64 and enough rows for 4 x order, at most half the record) and
    ``n_block_columns`` (None: the rest of the record)."""

    order: int
    n_block_rows: int | None = None
    n_block_columns: int | None = None


def control_era(signals, sampling_interval: float, parameters: ControlEraParameters) -> IdentificationResult:
    """Modes of a free-decay record ``signals`` (n_samples, n_channels) sampled every ``sampling_interval`` s, by
    python-control's ERA (see the module docstring)."""
    dt = check_sampling_interval(sampling_interval)
    data = as_signal_matrix(signals)
    n_samples, n_channels = data.shape
    order = check_positive_integer(parameters.order, "order")
    if parameters.n_block_rows is None:
        rows = max(64, -(-4 * order // n_channels))
        rows = max(1, min(rows, n_samples // 2))
    else:
        rows = check_positive_integer(parameters.n_block_rows, "n_block_rows")
    columns = (n_samples - rows if parameters.n_block_columns is None
               else check_positive_integer(parameters.n_block_columns, "n_block_columns"))
    if rows + columns > n_samples or columns < 1 or order > min(rows * n_channels, columns):
        raise IdentificationError(
            f"signals: {n_samples} samples of {n_channels} channels cannot hold a Hankel matrix of {rows} block rows "
            f"and {columns} columns for order {order}; record longer or ask for a lower order")
    markov = np.concatenate([np.zeros((1, n_channels)), data], axis=0).T[:, np.newaxis, :]
    try:
        system, singular_values = control.eigensys_realization(markov, order, rows, columns, dt=dt)
    except (ValueError, np.linalg.LinAlgError) as error:
        raise IdentificationError(f"signals: python-control's ERA failed: {error}") from None
    poles = np.linalg.eigvals(np.asarray(system.A))
    return build_identification_result(IdentificationMethod.CONTROL_ERA, poles, data, dt, np.asarray(singular_values),
                                       (rows * n_channels, columns))
