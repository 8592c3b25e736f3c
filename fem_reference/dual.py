"""Dual mixed C/F system: total flux q in RT0 (kept as a field), T in P0, qC in RT0.

With Mt = d (T, w), Mr = d (q, r), D = d (div q, w), R = d <q.n, r.n / h>_Gamma_R and the
boundary data b = d <T_D, r.n>_Gamma_D + d <T_inf, r.n>_Gamma_R (d the 2D thickness):

    rho c Mt T'                      + D q                         = S        (energy)
    - F_T k D^T T + F_T k R q + Mr (q - qC)                        = -F_T k b (qF = q - qC)
    - (1-F_T) k D^T T + (1-F_T) k R q + tau Mr qC' + Mr qC         = -(1-F_T) k b

the weak forms (qF, r) - F_T k (T, div r) = -F_T k <T_b, r.n> and its relaxing twin
(thesis eqs. (50)-(52), (78)-(81), docs/model.md#qf-elimination, docs/fem.md#dual). The q rows have
no time derivative (M rows zero: algebraic, enforced at t_{n+1} by cfcore.march). Temperature BCs
are natural, flux BCs essential on the TOTAL normal flux dofs, q_b = <g_out, 1>_f / <phi_b.n, 1>_f,
and there qC follows the boundary ODE tau F_T qC_b' + qC_b = (1 - F_T) q_b, which is
qC + tau qC' = -(1 - F_T) k dT/dn with F_T k dT/dn = -(q - qC).n. Fourier (no qC field):
u = [T, q]; otherwise u = [T, q, qC]. A temperature or flux value f(t) + gradient . x
(`cfcore.timefunc`) enters by superposition, both being linear in the value: b(t) = b_x +
f(t) b_1 and q_b(t) = q_x + f(t) q_1 with the unit-value data b_1, q_1 (exact rates f'(t)
for the qC boundary ODE). `load_q` (t) -> d (S_q, r) forces the interior qC rows.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
import scipy.sparse as sp
from skfem import CellBasis, ElementTriRT0, FacetBasis, Mesh

from cfcore.material import Material
from cfcore.scene import Scene, SceneError
from cfcore.system import Constraint, Load
from fem_reference import forms
from fem_reference.boundaries import SideCondition, ambient, evaluate, of_kind, side_conditions
from fem_reference.loads import QuadratureLoad
from fem_reference.primal import P0, thickness_factor


@dataclass(frozen=True)
class DualOperators:
    """Matrices of RT0 x P0 (module docstring); `dual_system` assembles them, not
    `cfcore.system.build_cf_system` (there is no gradient matrix: qF stays a field)."""

    mass_T: sp.csr_matrix
    mass_q: sp.csr_matrix
    div: sp.csr_matrix
    load_T: Load
    flux_boundary: Constraint
    boundary_data: np.ndarray | Callable[[float], np.ndarray] | None = None
    robin_q: sp.csr_matrix | None = None
    load_q: Load | None = None
    flux_dim: int = 2
    temperature_bound: float = 0.0  # max |T_D|, |T_inf| over the run (divergence guard)

    @property
    def n_T(self) -> int:
        """Temperature unknowns (P0 cells)."""
        return self.mass_T.shape[0]

    @property
    def n_q(self) -> int:
        """Flux unknowns (RT0 facets)."""
        return self.mass_q.shape[0]


@dataclass(frozen=True)
class DualSystem:
    """M u' + K u = load(t) with u = [T (n_T), q (n_f)[, qC (n_f)]] (see module docstring)."""

    M: sp.csr_matrix
    K: sp.csr_matrix
    load: Callable[[float], np.ndarray]
    constraint: Constraint
    n_T: int
    n_q: int
    material: Material
    operators: DualOperators
    flux_dofs: np.ndarray  # empty: the RT0 flux block is not element-local, nothing condenses
    boundary_power: Callable[[float], float]
    notes: tuple[str, ...] = ()

    @property
    def n(self) -> int:
        """All unknowns."""
        return self.n_T + self.n_q

    @property
    def temperature_bound(self) -> float:
        """max |T| of the natural temperature data (`cfcore.divergence.GrowthBound`: the
        data enter algebraic rows, which the energy bound does not see)."""
        return self.operators.temperature_bound

    def temperature(self, u: np.ndarray) -> np.ndarray:
        """The T block of states u."""
        return u[..., : self.n_T]

    def total_flux(self, u: np.ndarray) -> np.ndarray:
        """q (RT0 dofs), the total flux qF + qC."""
        n_f = self.operators.n_q
        return u[..., self.n_T : self.n_T + n_f]

    def stored_energy(self, u: np.ndarray) -> float:
        """rho c 1^T Mt T."""
        mat = self.material
        return float(mat.rho * mat.c * np.sum(self.operators.mass_T @ self.temperature(u)))

    def power(self, t: float) -> float:
        """Heat entering per unit time: sources plus the prescribed boundary influx."""
        return float(np.sum(self.operators.load_T(t))) + self.boundary_power(t)

    def power_of_load(self, F: np.ndarray, t: float) -> float:
        """P from the load already evaluated this step (its T rows) plus the boundary influx."""
        return float(np.sum(F[: self.n_T])) + self.boundary_power(t)


def _unit(condition):
    """The condition with value 0 (its gradient part) and the one with value 1 alone."""
    return replace(condition, value=0.0), replace(condition, value=1.0, gradient=())


def _flux_constraint(conds: list[SideCondition], basis: CellBasis) -> Constraint:
    """q_b = int_f g_out / int_f phi_b.n on flux and insulated facets (g_out = -value); a
    side whose value is f(t) + gradient . x adds f(t) times its unit-value q_b."""
    sides = of_kind(conds, "flux") + of_kind(conds, "insulated")
    if not sides:
        return Constraint.none()
    dofs, vals, timed = [], [], []
    for s in sides:
        fb = FacetBasis(basis.mesh, basis.elem, facets=s.facets)
        x = np.asarray(fb.global_coordinates())
        C = forms.normal_mass.assemble(fb).diagonal()
        d = basis.get_dofs(s.facets).all()

        def q_b(cond, fb=fb, x=x, C=C, d=d):  # phi_b.n is constant on its facet
            g_out = -evaluate(cond, x) if cond.kind == "flux" else np.zeros(x.shape[1:])
            return forms.normal_load.assemble(fb, g=g_out)[d] / C[d]

        f = s.condition.history if s.condition.kind == "flux" else None
        fixed, unit = _unit(s.condition) if f is not None else (s.condition, None)
        dofs.append(d)
        vals.append(q_b(fixed))
        timed.append(None if f is None else (f, q_b(unit)))
    listed = np.concatenate(dofs)
    all_dofs, first = np.unique(listed, return_index=True)  # a shared dof: first side wins
    offsets = np.cumsum([0] + [len(d) for d in dofs])
    terms = []
    for k, term in enumerate(timed):
        if term is not None:
            w = np.zeros(len(listed))
            w[offsets[k]:offsets[k + 1]] = term[1]
            terms.append((term[0], w[first]))
    return Constraint.timed(all_dofs, np.concatenate(vals)[first], terms)


def _largest(f, end: float) -> float:
    """max |f| over [0, end]: a table's values, an expression sampled at 1001 times."""
    values = f.values if not f.text else [f.at(t) for t in np.linspace(0.0, end, 1001)]
    return float(np.nanmax(np.abs(values)))


def _temperature_data(conds: list[SideCondition], basis_q: CellBasis, scale: float,
                      end: float):
    """b = d <T_D, r.n> + d <T_inf, r.n>_Robin, R = d <r.n / h, s.n> and max |T_D|, |T_inf|;
    b is a function of t when a temperature value is f(t) + gradient . x (b is linear in
    the value)."""
    mesh = basis_q.mesh
    b = np.zeros(basis_q.N)
    robin = sp.csr_matrix((basis_q.N, basis_q.N))
    timed, bound = [], 0.0
    for s in of_kind(conds, "temperature") + of_kind(conds, "convection"):
        fb = FacetBasis(mesh, basis_q.elem, facets=s.facets)
        x = np.asarray(fb.global_coordinates())
        c = s.condition
        if c.kind == "temperature":
            f = c.history
            fixed, unit = _unit(c) if f is not None else (c, None)
            T_x = evaluate(fixed, x)
            b += scale * forms.normal_load.assemble(fb, g=T_x)
            bound = max(bound, float(np.abs(T_x).max(initial=0.0)))
            if f is not None:
                timed.append((f, scale * forms.normal_load.assemble(fb, g=evaluate(unit, x))))
                bound += _largest(f, end)
        else:
            if c.h <= 0.0:
                raise SceneError(f"boundary {s.side!r}: convection needs h > 0")
            b += scale * forms.normal_load.assemble(fb, g=ambient(c, x))
            robin = robin + scale / c.h * forms.normal_mass.assemble(fb)
            bound = max(bound, abs(float(c.T_inf)))
    if not timed:
        return b, robin, bound

    def data(t: float) -> np.ndarray:
        return b + sum(f.at(t) * unit for f, unit in timed)

    return data, robin, bound


def dual_operators(scene: Scene, mesh: Mesh) -> tuple[DualOperators, CellBasis, CellBasis]:
    """Mt, Mr, D, boundary data and loads of RT0 x P0 on a triangle mesh."""
    if mesh.dim() != 2:
        raise SceneError("formulation 'dual' (RT0 x P0) needs a 2D triangle mesh")
    scale = thickness_factor(scene)
    basis_q = CellBasis(mesh, ElementTriRT0())
    basis_T = basis_q.with_element(P0[2]())
    mass_T = scale * forms.mass.assemble(basis_T)
    mass_q = scale * forms.vector_mass.assemble(basis_q)
    D = scale * forms.divergence.assemble(basis_q, basis_T)  # (n_T, n_f)
    conds = side_conditions(scene, mesh)
    b, robin, bound = _temperature_data(conds, basis_q, scale, scene.time.end)
    source = QuadratureLoad(basis_T, scene.sources, scale, scene.domain)
    ops = DualOperators(
        mass_T=sp.csr_matrix(mass_T), mass_q=sp.csr_matrix(mass_q),
        div=sp.csr_matrix(D), load_T=source, flux_dim=2, boundary_data=b,
        robin_q=sp.csr_matrix(robin), flux_boundary=_flux_constraint(conds, basis_q),
        temperature_bound=bound,
    )
    return ops, basis_T, basis_q


def dual_system(ops: DualOperators, material: Material) -> DualSystem:
    """Assemble M, K, load and the essential flux constraint (module docstring)."""
    n_T, n_f = ops.n_T, ops.n_q
    rc, k = material.rho * material.c, material.k
    Mt, Mr, D, R = ops.mass_T, ops.mass_q, ops.div, ops.robin_q
    con_q = ops.flux_boundary
    cattaneo = material.has_cattaneo_flux
    k_F = material.F_T * k if cattaneo else k
    zT, zq = sp.csr_matrix((n_T, n_T)), sp.csr_matrix((n_f, n_f))
    b_data = ops.boundary_data if ops.boundary_data is not None else np.zeros(n_f)
    data = b_data if callable(b_data) else (lambda t: b_data)
    if not cattaneo:
        M = sp.block_diag([rc * Mt, zq], format="csr")
        K = sp.bmat([[None, D], [-k_F * D.T, Mr + k_F * R]], format="csr")
        def load(t: float) -> np.ndarray:
            return np.concatenate([ops.load_T(t), -k_F * data(t)])

        constraint = con_q.shifted(n_T)
        n_q = n_f
    else:
        tau, F_T, k_C = material.tau, material.F_T, (1.0 - material.F_T) * k
        # boundary flux dofs: replace the qC rows by tau F_T qC_b' + qC_b = (1 - F_T) q_b
        keep = np.ones(n_f)
        keep[con_q.dofs] = 0.0
        Keep, Bnd = sp.diags(keep), sp.diags(1.0 - keep)
        M = sp.block_diag([rc * Mt, zq, Keep @ (tau * Mr) + tau * F_T * Bnd], format="csr")
        K = sp.bmat(
            [
                [zT, D, None],
                [-k_F * D.T, Mr + k_F * R, -Mr],
                [Keep @ (-k_C * D.T), Keep @ (k_C * R) - (1.0 - F_T) * Bnd, Keep @ Mr + Bnd],
            ],
            format="csr",
        )
        def load(t: float) -> np.ndarray:
            b = data(t)
            f_q = -k_C * b if ops.load_q is None else ops.load_q(t) - k_C * b
            return np.concatenate([ops.load_T(t), -k_F * b, keep * f_q])

        constraint = con_q.shifted(n_T)
        n_q = 2 * n_f
    M = sp.csr_matrix(M)
    M.eliminate_zeros()  # rows left empty are algebraic for cfcore.march
    D_b = D[:, con_q.dofs].tocsr()

    def boundary_power(t: float) -> float:
        """-1^T D q_b: the prescribed influx through flux boundaries."""
        return -float(np.sum(D_b @ con_q.values(t))) if len(con_q.dofs) else 0.0

    notes = ("dual mixed RT0 x P0: qF kept as a field (algebraic rows)",)
    return DualSystem(
        M, sp.csr_matrix(K), load, constraint, n_T, n_q, material, ops,
        np.zeros(0, dtype=np.int64), boundary_power, notes,
    )
