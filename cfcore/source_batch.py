"""The heat input of `cfcore.sources.SourceEvaluator` at many times in one pass.

Per step the evaluator finds the points within a source's reach of its centre c(t), samples
(or cell-averages, `cfcore.cell_sampling`) the profile there and renormalises the row to the
body's share of the power (erratum E6),

    P_i(t_j) = P_body(c_j) g(x_i - c_j) w_i / sum_k g(x_k - c_j) w_k,

about 300 us of Python a step on the 1e4-particle square path (measured), twice its lattice
solve. Here the steps of a chunk share one candidate set (the points within reach of the
first centre plus the group's largest distance from it) while their centres stay within
SPAN reach of the first, every (step, point) pair within reach is evaluated in one compiled
loop (`cfcore.source_kernels`; numpy arrays without numba) and the rows are renormalised by
a segmented sum. A still source's cached distribution is scaled per row. What this module
does not batch (goldak, the cylindrical and expression profiles, dual cells of clouds) is
evaluated step by step as before. Both ways agree to round-off (the row sums are summed in
another order; tests/cfcore/test_load_batch.py).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from cfcore.cell_sampling import COMPILED, HARD_EDGED, LatticeCells

if TYPE_CHECKING:
    from cfcore.scene import Source
    from cfcore.sources import SourceEvaluator

POINT_SAMPLED = ("gaussian", "truncated-gaussian", "uniform")
# the steps of a group stay within SPAN reach of its first centre (the numpy path: 0.5, its
# (steps x candidates) temporaries grow with the span): the compiled rows test a candidate
# in ~4 ns (16 steps x 353 candidates in 23 us, point-sampled, measured), so one tree query
# and one call serve a 16-step chunk of the 1e4 square path
SPAN = 2.0
# lattice cells by the per-step erf tables of `cfcore.cell_tables` (False: cell by cell,
# `cfcore.source_kernels.group_rows`, the same numbers bitwise; tests/cfcore/test_cell_tables.py)
TABLES = True
_NO_CELLS = np.zeros((0, 2))
_NO_CAND = np.zeros(0, dtype=np.int64)
_NO_SCALE = np.zeros(0)
_NO_OUT = np.zeros((0, 0))
_NO_ENTRIES = (np.zeros((0, 0), dtype=np.int64), np.zeros((0, 0)), np.zeros(0, dtype=np.int64))


def positions(s: Source, times: np.ndarray) -> np.ndarray:
    """(m, d) centres: `Source.position_at` at every time (the legs summed in its order;
    compiled, `source_kernels.centres`: ~6 numpy calls a leg were 18 us a chunk)."""
    if COMPILED and s.path:
        from cfcore.source_kernels import centres

        d = len(s.position)
        vel = np.empty((len(s.path), d))
        for k, leg in enumerate(s.path):
            vel[k] = leg.velocity[:d]  # one value or d, broadcast as in the numpy sum
        out = np.empty((len(times), d))
        centres(np.asarray(s.position, dtype=float), np.array([leg.until for leg in s.path],
                dtype=float), vel, np.ascontiguousarray(times, dtype=float), out)
        return out
    x = np.broadcast_to(np.asarray(s.position, dtype=float), (len(times), len(s.position)))
    t_prev = 0.0
    for leg in s.path:
        span = np.maximum(np.minimum(times, leg.until) - t_prev, 0.0)
        x = x + span[:, None] * np.asarray(leg.velocity[: x.shape[1]], dtype=float)
        t_prev = leg.until
    return x


def _batches(ev: SourceEvaluator, s: Source) -> bool:
    """True when the moving source's rows are evaluated here rather than step by step."""
    if s.shape not in POINT_SAMPLED or not np.isfinite(s.reach):
        return False
    if s.shape == "uniform" and s.radius == 0.0:
        return False
    hard = ev.cells is not None and s.shape in HARD_EDGED and s.radius > 0.0
    return not hard or isinstance(ev.cells, LatticeCells)


def evaluate(ev: SourceEvaluator, times: np.ndarray, out: np.ndarray) -> None:
    """out[j] += ev(t_j) for every time (out: (m, N), any strides)."""
    times = np.asarray(times, dtype=float)
    for i, s in enumerate(ev.sources):
        on = np.flatnonzero((times >= s.on[0]) & (times <= s.on[1]))  # `Source.active`
        if not on.size:
            continue
        f = ev.histories[i]
        scale = None if f is None else np.array([f.at(float(t)) for t in times[on]])
        still = not s.moving
        if still or not _batches(ev, s):
            from cfcore import profiles

            if still and not profiles.varies_in_time(s):
                idx, q = ev._distribution(i, s, float(times[on[0]]))
                rows = q[None, :] if scale is None else q[None, :] * scale[:, None]
                out[on[:, None], idx[None, :]] += rows
                continue
            for n, j in enumerate(on):
                idx, q = ev._distribution(i, s, float(times[j]))
                out[j, idx] += q if scale is None else q * scale[n]
            continue
        _moving(ev, s, times[on], on, scale, out)


def _moving(ev: SourceEvaluator, s: Source, times: np.ndarray, rows: np.ndarray,
            scale: np.ndarray | None, out: np.ndarray, entries: tuple = (),
            groups: list | None = None, c: np.ndarray | None = None) -> None:
    """Add a moving point-sampled or lattice-cell-averaged source's rows to out[rows] (or
    store them as `entries`, `sparse_rows`; `groups`: those of `_groups`, and c the
    centres, when known)."""
    c = positions(s, times)[:, :ev.dim] if c is None else c
    hard, reach = _reach(ev, s)
    for j, end, cand in (groups if groups is not None else _groups(ev, c, reach)):
        _group(ev, s, c[j:end], cand, reach, hard,
               rows[j:end], None if scale is None else scale[j:end], out, entries)


def _groups(ev: SourceEvaluator, c: np.ndarray, reach: float):
    """(first, end, candidates) of the groups of consecutive centres (module doc)."""
    span = (SPAN if COMPILED else 0.5) * reach
    j = 0
    while j < len(c):
        anchor = c[j]
        d2 = np.sum((c[j:] - anchor) ** 2, axis=1)
        far = np.flatnonzero(d2 > span**2)
        end = j + (int(far[0]) if far.size else len(c) - j)
        # every point within reach of a centre of the group is within reach + its distance
        # from the anchor (the numpy path's groups: 1.5 reach, as the per-step `_within`)
        near = reach + (float(np.sqrt(d2[:end - j].max())) if COMPILED else span)
        cand = np.asarray(ev.tree.query_ball_point(anchor, near), dtype=np.intp)
        cand.sort()
        yield j, end, cand
        j = end


def sparse_applies(ev: SourceEvaluator) -> bool:
    """True when `sparse_rows` serves: one moving source that the compiled rows evaluate."""
    if not COMPILED or len(ev.sources) != 1:
        return False
    s = ev.sources[0]
    if not s.moving or not _batches(ev, s):
        return False
    hard = ev.cells is not None and s.shape in HARD_EDGED and s.radius > 0.0
    return not hard or ev.cells.lo.shape[1] in (2, 3)  # type: ignore[union-attr]


def sparse_rows(ev: SourceEvaluator, times: np.ndarray):
    """(E_idx (m, cap), E_val (m, cap), E_cnt (m,)): the one source's heat input at each
    time as entries (`sparse_applies`; `evaluate` would add the same into dense rows), cap
    the most entries a row holds (at least 1), zeros beyond each row's E_cnt."""
    times = np.asarray(times, dtype=float)
    s, f = ev.sources[0], ev.histories[0]
    on = np.flatnonzero((times >= s.on[0]) & (times <= s.on[1]))
    hard, reach = _reach(ev, s)
    c = np.ascontiguousarray(positions(s, times[on])[:, :ev.dim])
    scale = None if f is None else np.array([f.at(float(t)) for t in times[on]])
    if hard and _tables(ev):  # one call for every step, no candidate sets
        from cfcore.lattice_reach import SLACK, box_cap

        cap = box_cap(c, reach * (1.0 + SLACK), *ev.grid[:2])  # type: ignore[index]
        E = _no_entries(len(times), cap)
        if len(on):
            _group_compiled(ev, s, c, _NO_CAND, reach, True, on, scale, _NO_OUT,
                            _target(ev, s, c), E)
    else:
        groups = _lattice_groups(ev, c, reach)
        if groups is None:
            groups = list(_groups(ev, c, reach))
        E = _no_entries(len(times), max([len(g[2]) for g in groups] + [1]))  # candidates
        if len(on):
            _moving(ev, s, times[on], on, scale, _NO_OUT, E, groups, c)
    # the candidates of a group were 604 a row against the 69 entries of the 2D 1e4 plate
    # (measured): narrowed to the entries, the consumers' passes over (m, cap) shrink alike
    width = max(int(E[2].max(initial=0)), 1)
    return E if width == E[0].shape[1] else (E[0][:, :width].copy(), E[1][:, :width].copy(),
                                             E[2])


def _no_entries(m: int, cap: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(E_idx, E_val, E_cnt) of m rows of cap entries, all zero."""
    return (np.zeros((m, cap), dtype=np.int64), np.zeros((m, cap)),
            np.zeros(m, dtype=np.int64))


def _lattice_groups(ev: SourceEvaluator, c: np.ndarray, reach: float) -> list | None:
    """`_groups` by the lattice's index boxes (`cfcore.lattice_reach`), None off a lattice."""
    grid = ev.grid if COMPILED else None
    if grid is None:
        return None
    from cfcore.lattice_reach import groups

    bounds, cand, starts = groups(c, float(reach), SPAN * reach, ev.points, *grid)
    return [(int(bounds[k]), int(bounds[k + 1]), cand[starts[k]:starts[k + 1]])
            for k in range(len(bounds) - 1)]


def _reach(ev: SourceEvaluator, s: Source) -> tuple[bool, float]:
    """(cell averaged, the distance within which a point's value is nonzero): the source's
    reach, plus the cells' pad where a hard-edged profile is averaged over them."""
    hard = ev.cells is not None and s.shape in HARD_EDGED and s.radius > 0.0
    return hard, s.reach + (ev.cells.pad if hard and ev.cells is not None else 0.0)


def _group(ev: SourceEvaluator, s: Source, c: np.ndarray, cand: np.ndarray, reach: float,
           hard: bool, rows: np.ndarray, scale: np.ndarray | None, out: np.ndarray,
           entries: tuple = ()) -> None:
    """One candidate set's steps: every (step, point) within reach at once (compiled,
    `cfcore.source_kernels`, where numba is present and the cells are 2D or 3D)."""
    target = _target(ev, s, c)
    if COMPILED and (not hard or ev.cells.lo.shape[1] in (2, 3)):  # type: ignore[union-attr]
        _group_compiled(ev, s, c, cand, reach, hard, rows, scale, out, target, entries)
        return
    r2 = np.sum((ev.points[cand][None, :, :] - c[:, None, :]) ** 2, axis=2)  # (m, n_cand)
    step, col = np.nonzero(r2 <= reach**2)  # row-major: per step in the candidates' order
    idx = cand[col]
    if hard:
        assert isinstance(ev.cells, LatticeCells)
        d = ev.cells.lo.shape[1]
        from cfcore.cell_sampling import cell_average

        g = cell_average(s.shape, s.radius, c[step][:, :d], ev.cells.lo[idx], ev.cells.hi[idx])
    elif s.shape == "uniform":
        g = np.ones(idx.size)
    else:
        g = np.exp(-r2[step, col] / s.radius**2)
    gw = g * ev.weights[idx]
    if not ev.normalise:
        q = target[step] * gw
    else:
        total = np.bincount(step, gw, minlength=len(c))
        _nearest(ev, c, np.flatnonzero(total <= 0.0), target, rows, scale, out)
        q = target[step] * gw / np.where(total <= 0.0, 1.0, total)[step]
    if scale is not None:
        q = q * scale[step]
    out[rows[step], idx] += q  # each (step, point) pair once


def _target(ev: SourceEvaluator, s: Source, c: np.ndarray) -> np.ndarray:
    """T_j of `source_kernels`: the body's power at each centre, or the thesis's q_max."""
    if ev.normalise:
        return _targets(ev, s, c)
    from cfcore.sources import power_to_peak

    return np.full(len(c), power_to_peak(float(s.power), s.shape, s.radius, dim=ev.dim,
                                         thickness=ev.thickness))


def _tables(ev: SourceEvaluator) -> bool:
    """True when the cell averages come from `cfcore.cell_tables` (a sorted full lattice)."""
    return COMPILED and TABLES and isinstance(ev.cells, LatticeCells) and ev.grid is not None


def _group_compiled(ev: SourceEvaluator, s: Source, c: np.ndarray, cand: np.ndarray,
                    reach: float, hard: bool, rows: np.ndarray, scale: np.ndarray | None,
                    out: np.ndarray, target: np.ndarray, entries: tuple = ()) -> None:
    """`_group` by `source_kernels.group_rows`: no (steps x candidates) temporaries."""
    from cfcore import source_kernels as sk
    from cfcore.cell_sampling import _WQ, _XI

    if hard:
        assert isinstance(ev.cells, LatticeCells)
        kind, lo, hi = sk.CELL, ev.cells.lo, ev.cells.hi
    else:
        kind, lo, hi = (sk.POINT_ONE if s.shape == "uniform" else sk.POINT_EXP), _NO_CELLS, \
            _NO_CELLS
    empty = np.zeros(len(c), dtype=bool)
    if hard and _tables(ev):  # cand unused: each step's own box of the grid
        assert isinstance(ev.cells, LatticeCells) and ev.grid is not None
        from cfcore.cell_tables import lattice_rows

        lattice_rows(s.shape == "uniform", float(s.radius), float(reach), ev.points, *ev.grid,
                     np.ascontiguousarray(c, dtype=float), lo, hi, *ev.cells.lines(),
                     ev.weights, target, ev.normalise, _NO_SCALE if scale is None else scale,
                     np.asarray(rows, dtype=np.int64), out, empty, *(entries or _NO_ENTRIES))
    else:
        sk.group_rows(kind, s.shape == "uniform", float(s.radius), float(reach), ev.points,
                      np.asarray(cand, dtype=np.int64), np.ascontiguousarray(c, dtype=float),
                      lo, hi, _XI, _WQ, ev.weights, target, ev.normalise,
                      _NO_SCALE if scale is None else scale, np.asarray(rows, dtype=np.int64),
                      out, empty, *(entries or _NO_ENTRIES))
    if entries:
        for e in np.flatnonzero(empty):  # no point within reach: the nearest one's entry
            _, near = ev.tree.query(c[e])
            entries[0][rows[e], 0] = near
            entries[1][rows[e], 0] = target[e] if scale is None else target[e] * scale[e]
            entries[2][rows[e]] = 1
        return
    _nearest(ev, c, np.flatnonzero(empty), target, rows, scale, out)


def _nearest(ev: SourceEvaluator, c: np.ndarray, empty: np.ndarray, target: np.ndarray,
             rows: np.ndarray, scale: np.ndarray | None, out: np.ndarray) -> None:
    """No point within reach of the centres `empty`: the power on the nearest point."""
    for e in empty:
        _, near = ev.tree.query(c[e])
        out[rows[e], near] += target[e] if scale is None else target[e] * scale[e]


def _targets(ev: SourceEvaluator, s: Source, c: np.ndarray) -> np.ndarray:
    """`SourceEvaluator.body_power` at each centre: the full power where the profile's
    support lies inside a box-shaped body (`source_support._support_inside`, vectorised;
    its per-step call was half the batch on the square path), else the per-step call."""
    out = np.empty(len(c))
    dom = ev.domain
    inside = np.zeros(len(c), dtype=bool)
    if dom is not None and dom.shape in ("interval", "rectangle", "box"):
        rho = 9.0 * s.radius if s.shape == "gaussian" else s.radius
        size = np.asarray(dom.size, dtype=float)[: c.shape[1]]
        if len(size) == c.shape[1]:
            if COMPILED:  # ~6 numpy calls were 8 us a chunk (measured)
                from cfcore.source_kernels import inside_box

                inside_box(np.ascontiguousarray(c, dtype=float), float(rho), size, inside)
            else:
                inside = np.all(c - rho >= 0.0, axis=1) & np.all(c + rho <= size, axis=1)
    out[inside] = float(s.power) * 1.0  # body_power: P times the share 1
    if not inside.all():
        for j in np.flatnonzero(~inside):
            out[j] = ev.body_power(s, c[j])
    return out
