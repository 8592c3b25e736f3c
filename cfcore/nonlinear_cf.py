"""The nonlinear C/F block system with k(T), c(T), tau(T) (issue 16; docs/model.md).

`cfcore.system.build_cf_system` with the properties evaluated at the current temperatures
(thesis eqs. (80)-(87), k_F = F_T k(T), k_C = (1 - F_T) k(T)), u = [T, qC]:

    C(u) = | rho c(T) M_T        0       |    K(u) = | K_F(T) + R      div  |
           |       0        tau(T) M_q   |           | M_q k_C(T) grad  M_q  |

so C(u) u' + K(u) u = [S, 0]: the energy row rho c(T) M_T T' - div(k_F grad T) + div qC = S
and the Cattaneo row tau(T) qC' + qC + k_C(T) grad T = 0 on the flux space (R the Robin
part). A discretisation supplies the four T-dependent blocks (`Blocks`); `cfcore.newton`
integrates the result (its tangent is C, K at the current state: dC/dT, dK/dT left out).
1^T div = 0 and 1^T K_F = 0 (without R), so the energy rows conserve like Fourier's: the
stored energy (enthalpy form) is unchanged by qC and the energy check is the one of
`cfcore.nonlinear`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from cfcore.fixed_pattern import BlockAssembly

Matrix = Callable[[np.ndarray], sp.spmatrix]


@dataclass(frozen=True)
class Blocks:
    """The T-dependent blocks of a discretisation (each a function of the temperatures):

    capacity_T  rho c(T) M_T (n_T x n_T)      conduction_F  K_F(T) + R (n_T x n_T)
    relaxation  tau(T) M_q (n_q x n_q)        coupling      M_q k_C(T) grad (n_q x n_T)

    with the constant div (n_T x n_q) and M_q; `fixed_C`, `fixed_K`: the capacity (tau and
    c constant) or the conduction (k constant) does not depend on T, so it is built once."""

    n_T: int
    capacity_T: Matrix
    relaxation: Matrix
    conduction_F: Matrix
    coupling: Matrix
    div: sp.spmatrix
    mass_q: sp.spmatrix
    fixed_C: bool = False
    fixed_K: bool = False


def block_callbacks(b: Blocks) -> tuple[Matrix, Matrix]:
    """(C(u), K(u)) of the module docstring as functions of the whole state u = [T, qC]."""
    div, mass_q = sp.csr_matrix(b.div), sp.csr_matrix(b.mass_q)
    cache: dict[str, sp.csr_matrix] = {}
    # the blocks' values scattered into the recorded pattern (`cfcore.fixed_pattern`):
    # scipy's block_diag and bmat took 9.7 of 41 s CPU of cfvar-enthalpy at 20 (measured)
    assemble_C, assemble_K = BlockAssembly(), BlockAssembly()

    def capacity(u: np.ndarray) -> sp.csr_matrix:
        if "C" in cache:
            return cache["C"]
        T = u[: b.n_T]
        C = assemble_C([[b.capacity_T(T), None], [None, b.relaxation(T)]])
        if b.fixed_C:
            cache["C"] = C
        return C

    def conduction(u: np.ndarray) -> sp.csr_matrix:
        if "K" in cache:
            return cache["K"]
        T = u[: b.n_T]
        K = assemble_K([[b.conduction_F(T), div], [b.coupling(T), mass_q]])
        if b.fixed_K:
            cache["K"] = K
        return K

    return capacity, conduction


def block_load(ops) -> Callable[[float], np.ndarray]:
    """[load_T(t), load_q(t) or 0] of `cfcore.system.Operators` (the Cattaneo rows unforced
    unless the operators force them, e.g. a manufactured solution)."""
    zeros_q = np.zeros(ops.n_q)

    def load(t: float) -> np.ndarray:
        f_q = ops.load_q(t) if ops.load_q is not None else zeros_q
        return np.concatenate([ops.load_T(t), f_q])

    return load
