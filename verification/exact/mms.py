"""Manufactured solutions for the two-field C/F system, forcing derived with sympy.

Two-field form (docs/model.md#two-field-system; thesis eqs. (78)-(87) with the erratum-E1/E2
fixes):

    rho c T_t + div(qF + qC) = S_T,     qF = -F_T k grad T,
    tau qC_t + qC + (1 - F_T) k grad T = S_q.

Pick a smooth T(x, t) and a flux qC(x, t), then S_T and S_q follow by differentiation
(Roache 2002). qC may be given, "quasi-static" (qC = -(1 - F_T) k grad T, S_q = tau qC_t) or
"relaxed": the exact solution of the qC row with S_q = 0,

    qC = e^{-t/tau} [qC(x, 0) - (1 - F_T) k/tau int_0^t e^{s/tau} grad T(x, s) ds],
    qC(x, 0) = -(1 - F_T) k grad T(x, 0),

so only the energy row is forced. Expressions use the symbols x, y, z (first d) and t.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

X = sp.symbols("x y z", real=True)
t_sym = sp.Symbol("t", real=True)


def _vec(f, n):
    """Evaluate a lambdified vector field and stack it to (N, d)."""
    return np.stack([np.broadcast_to(np.asarray(c, dtype=float), (n,)) for c in f], axis=-1)


class ManufacturedSolution:
    """A chosen T(x, t), qC(x, t) and the sources that make them solve the C/F system."""

    def __init__(self, T, *, k, rho, c, tau=0.0, F_T=1.0, dim=1, qC="quasi-static"):
        if dim not in (1, 2, 3):
            raise ValueError(f"dim must be 1, 2 or 3, got {dim}")
        self.dim, self.k, self.rho, self.c = dim, k, rho, c
        self.tau, self.F_T = tau, F_T
        self.coords = X[:dim]
        names = {str(s): s for s in (*X, t_sym)}
        self.T_expr = sp.sympify(T, locals=names) if isinstance(T, str) else sp.sympify(T)
        kk, rc = sp.nsimplify(k), sp.nsimplify(rho) * sp.nsimplify(c)
        ta, ft = sp.nsimplify(tau), sp.nsimplify(F_T)
        grad = [sp.diff(self.T_expr, s) for s in self.coords]
        self.qC_expr = self._make_qC(qC, grad, kk, ta, ft)
        self.qF_expr = [-ft * kk * g for g in grad]
        self.q_expr = [a + b for a, b in zip(self.qF_expr, self.qC_expr)]
        div_q = sum(sp.diff(qi, s) for qi, s in zip(self.q_expr, self.coords))
        self.source_T_expr = sp.simplify(rc * sp.diff(self.T_expr, t_sym) + div_q)
        self.source_q_expr = [
            sp.simplify(ta * sp.diff(qc, t_sym) + qc + (1 - ft) * kk * g)
            for qc, g in zip(self.qC_expr, grad)
        ]
        args = (*self.coords, t_sym)
        self._T = sp.lambdify(args, self.T_expr, "numpy")
        self._grad = sp.lambdify(args, grad, "numpy")
        self._qC = sp.lambdify(args, self.qC_expr, "numpy")
        self._q = sp.lambdify(args, self.q_expr, "numpy")
        self._ST = sp.lambdify(args, self.source_T_expr, "numpy")
        self._Sq = sp.lambdify(args, self.source_q_expr, "numpy")

    @classmethod
    def from_material(cls, T, material, dim=1, qC="quasi-static"):
        """Take k, rho, c, tau, F_T from a cfcore Material (or anything with those fields)."""
        m = material
        return cls(T, k=m.k, rho=m.rho, c=m.c, tau=m.tau, F_T=m.F_T, dim=dim, qC=qC)

    def _make_qC(self, qC, grad, kk, ta, ft):
        quasi = [-(1 - ft) * kk * g for g in grad]
        if isinstance(qC, str):
            if qC == "quasi-static" or (qC == "relaxed" and ta == 0):
                return quasi
            if qC == "relaxed":
                s = sp.Symbol("s", real=True)
                out = []
                for g, q0 in zip(grad, quasi):
                    integral = sp.integrate(sp.exp(s / ta) * g.subs(t_sym, s), (s, 0, t_sym))
                    expr = sp.exp(-t_sym / ta) * (
                        q0.subs(t_sym, 0) - (1 - ft) * kk / ta * integral
                    )
                    out.append(sp.simplify(expr))
                return out
            raise ValueError(f"qC must be 'quasi-static', 'relaxed' or expressions, got {qC!r}")
        names = {str(v): v for v in (*X, t_sym)}
        exprs = [sp.sympify(e, locals=names) if isinstance(e, str) else sp.sympify(e) for e in qC]
        if len(exprs) != self.dim:
            raise ValueError(f"qC needs {self.dim} components, got {len(exprs)}")
        return exprs

    def _args(self, x, t):
        x = np.asarray(x, dtype=float)
        pts = x.reshape(-1, 1) if self.dim == 1 and x.ndim <= 1 else np.atleast_2d(x)
        if pts.shape[1] != self.dim:
            raise ValueError(f"points must have {self.dim} columns, got shape {x.shape}")
        return pts.shape[0], [*(pts[:, i] for i in range(self.dim)), t]

    def _scalar(self, f, x, t):
        n, args = self._args(x, t)
        return np.broadcast_to(np.asarray(f(*args), dtype=float), (n,)).copy()

    def _vector(self, f, x, t):
        n, args = self._args(x, t)
        return _vec(f(*args), n)

    def T(self, x, t):
        """Temperature at points x ((N,) in 1D or (N, d)): (N,)."""
        return self._scalar(self._T, x, t)

    def grad_T(self, x, t):
        """Temperature gradient (N, d)."""
        return self._vector(self._grad, x, t)

    def qC(self, x, t):
        """Cattaneo flux (N, d)."""
        return self._vector(self._qC, x, t)

    def qF(self, x, t):
        """Fourier flux -F_T k grad T (N, d)."""
        return -self.F_T * self.k * self.grad_T(x, t)

    def q_total(self, x, t):
        """qF + qC (N, d)."""
        return self._vector(self._q, x, t)

    def source_T(self, x, t):
        """Energy-row forcing S_T [W/m^3] (N,)."""
        return self._scalar(self._ST, x, t)

    def source_q(self, x, t):
        """qC-row forcing S_q (N, d)."""
        return self._vector(self._Sq, x, t)

    def boundary_T(self, x, t):
        """Dirichlet data: T on the boundary points."""
        return self.T(x, t)

    def normal_flux(self, x, t, normal):
        """Outward total normal flux q . n at boundary points, normal (N, d) or (d,)."""
        n = np.broadcast_to(np.asarray(normal, dtype=float), (len(self.T(x, t)), self.dim))
        return np.sum(self.q_total(x, t) * n, axis=1)

    def residuals(self):
        """Symbolic residuals of both rows with the derived sources: all simplify to 0."""
        rc = sp.nsimplify(self.rho) * sp.nsimplify(self.c)
        kk, ta, ft = sp.nsimplify(self.k), sp.nsimplify(self.tau), sp.nsimplify(self.F_T)
        qF = [-ft * kk * sp.diff(self.T_expr, s) for s in self.coords]
        div = sum(sp.diff(a + b, s) for a, b, s in zip(qF, self.qC_expr, self.coords))
        energy = rc * sp.diff(self.T_expr, t_sym) + div - self.source_T_expr
        flux = [
            ta * sp.diff(qc, t_sym) + qc + (1 - ft) * kk * sp.diff(self.T_expr, s) - sq
            for qc, s, sq in zip(self.qC_expr, self.coords, self.source_q_expr)
        ]
        return [sp.simplify(e) for e in (energy, *flux)]


def default_solution(dim=1, **material):
    """A smooth non-polynomial T: exp(-t) prod sin(pi x_i) + x_1 t (for order studies)."""
    coords = X[:dim]
    T = sp.exp(-t_sym) * sp.prod([sp.sin(sp.pi * s) for s in coords]) + coords[0] * t_sym
    return ManufacturedSolution(T, dim=dim, **material)
