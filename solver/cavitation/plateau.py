"""A 1-D compliant slider with a contact plateau: the sphere's contact edge in one dimension.

A cut through the cup along the sliding direction: arc length ``x`` in ``[0, pi R]``, the
rigid gap of an eccentric head ``h_g = c - e cos((x - pi R / 2) / R)``, the constrained
column's compliance ``h0 = h_g + k_d p`` (19), the boundary layer ``h = max(Delta_b, h0)``
with the contact pressure ``p_c = max(0, Delta_b - h0) / k_d`` (9)-(12), both ends flooded
at ``p = 0``. With ``e > c`` the middle is a plateau in contact at ``h = Delta_b``, and the
gap climbs to microns within a fraction of a millimetre beside it: the band where the wear
of the sphere does not converge on its grids. The fluid is the mass-conserving condition on
the slider's finite volumes (:mod:`solver.cavitation.slider`: Poiseuille flux with the face
mean of ``h^3 / 12 mu``, Couette flux ``U h / 2`` at the face mean of the gap times the
film fraction of the node upwind), marched in time by backward Euler from a drained start
(the head in contact, the film full and at rest), as the sphere's steps are. The viscosity
is constant (``mu``), the eccentricity prescribed (the forward problem).

:func:`march` plays a case and returns the loads the fluid and the contact carry and the
wear integral of (13), so that its convergence in the node spacing can be measured where
the sphere's grids cannot go (1e3-1e4 nodes over the arc).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from solver.cavitation.fbns import Solution
from solver.cavitation.fbns import solve as fb_solve
from solver.errors import ParameterError
from solver.faces import segment
from solver.newton import held_at_switch
from solver.parameters import Parameters

Array = NDArray[np.float64]
Faces = Literal['mean', 'harmonic']


@dataclass(frozen=True)
class Plateau:
    """A case: the cup of ``P`` (clearance, cup radius, k_d, Delta_b, roughness, alpha_w),
    the eccentricity ``e`` over the clearance (above 1: a contact plateau), the sliding speed
    ``U`` (m/s, positive: towards larger x) and the viscosity ``mu`` (Pa s)."""

    P: Parameters
    e: float = 1.2
    U: float = 1e-3
    mu: float = 9e-3
    faces: Faces = 'mean'
    """The face coefficients: ``'mean'``, the face means of the node film (the sphere's);
    ``'harmonic'``, the segment rule of :mod:`solver.faces` on the node film ``h`` (for two
    open nodes the harmonic means of h and of h^3 over h)."""

    def __post_init__(self) -> None:
        if not (self.e > 0 and self.U > 0 and self.mu > 0):
            msg = f'plateau case e = {self.e!r}, U = {self.U!r}, mu = {self.mu!r}: all > 0'
            raise ParameterError(msg)
        if self.faces not in ('mean', 'harmonic'):
            msg = f"plateau case faces = {self.faces!r}: 'mean' or 'harmonic'"
            raise ParameterError(msg)

    def gap(self, x: Array) -> Array:
        """The rigid gap ``h_g`` at arc length ``x`` (m)."""
        P = self.P
        R = P.cup_radius
        return np.asarray(
            P.clearance - self.e * P.clearance * np.cos((x - 0.5 * np.pi * R) / R),
            dtype=np.float64,
        )


@dataclass(frozen=True)
class Loads:
    """What a march ends with (per unit width of the cut)."""

    fluid: float
    """The load the fluid pressure carries, N/m."""
    contact: float
    """The load the contact pressure carries, N/m."""
    wear: float
    """``int (h / R_a)^-alpha_w p_t dx``, the wear integral of (13) without ``k_w0 v``,
    N/m."""
    cavitated: float
    """The share of the nodes cavitated at the end."""


def edges(case: Plateau) -> tuple[float, float]:
    """Where the rigid gap of ``case`` reaches Delta_b: the plateau's ends, m (the compliant
    plateau is a little wider)."""
    P = case.P
    R, c = P.cup_radius, P.clearance
    cos = (c - P.boundary_layer) / (case.e * c)
    if not -1.0 < cos < 1.0:
        msg = f'plateau case e = {case.e!r}: the head does not reach Delta_b, no plateau'
        raise ParameterError(msg)
    half = R * float(np.arccos(cos))
    return 0.5 * np.pi * R - half, 0.5 * np.pi * R + half


def edge_graded(case: Plateau, n: int, ratio: float = 30.0, reach: float = 2e-3) -> Array:
    """``n`` nodes over the arc, the spacing ``ratio`` times finer at the plateau's ends
    (:func:`edges`) than far from them and growing linearly with the distance to the nearer
    end until, ``reach`` m from it, it is the far spacing: a grid that resolves the band of
    micron gaps beside the contact with few nodes. Refined by ``n`` alone (the same map)."""
    if n < 5 or not (ratio >= 1.0 and reach > 0):
        msg = f'edge-graded grid n = {n}, ratio = {ratio!r}, reach = {reach!r}'
        raise ParameterError(msg)
    L = np.pi * case.P.cup_radius
    fine = np.linspace(0.0, L, 20001)
    d = np.min(np.abs(fine[:, None] - np.array(edges(case))[None, :]), axis=1)
    spacing = np.minimum(1.0, 1.0 / ratio + (1.0 - 1.0 / ratio) * d / reach)
    density = 1.0 / spacing
    cdf = np.concatenate([[0.0], np.cumsum(0.5 * (density[1:] + density[:-1]) * np.diff(fine))])
    x = np.interp(np.linspace(0.0, cdf[-1], n), cdf, fine)
    x[0], x[-1] = 0.0, L
    return np.asarray(x, dtype=np.float64)


@dataclass
class Cut:
    """The discretised cut of a step of :func:`march` (or of
    :func:`solver.cavitation.swing.march`): its nodes and their film, and the fluid's balance
    on the finite volumes of the inner nodes (the unknowns, m = n - 2 of them) at the sliding
    speed ``U`` (m/s, either sign: the film fraction of each face's Couette flux is that of
    the node upwind)."""

    case: Plateau
    U: float
    """The sliding speed of the step, m/s."""
    dt: float
    """The time step, s."""
    dx: Array
    """(n - 1,) face spacings, m."""
    w: Array
    """(n,) the nodes' control volumes (per unit width), m: half way to each neighbour."""
    hg: Array
    """(n,) the rigid gap, m."""
    switch: Array
    """(m,) the pressure at which an inner node's h0 reaches Delta_b, Pa (0 where it is open
    at p = 0)."""
    before: Array
    """(m,) the film content h (1 - r) of the inner nodes at the step's start, m."""

    def film(self, p_in: Array) -> tuple[Array, Array, Array]:
        """The pressure with its ends, the film h and dh/dp, (n,) each, for the inner
        pressures ``p_in`` (m,) Pa."""
        k, Db = self.case.P.k_d, self.case.P.boundary_layer
        p = np.concatenate([[0.0], p_in, [0.0]])
        h0 = self.hg + k * p
        open_ = h0 > Db
        return p, np.where(open_, h0, Db), np.where(open_, k, 0.0)

    def faces(self, h: Array, dh: Array) -> tuple[Array, Array, tuple[Array, Array, Array, Array]]:
        """The face coefficients of the film ``h`` (n,) m with ``dh/dp`` (n,) m/Pa: the
        Poiseuille ``h^3 / 12 mu`` (n - 1,) and the Couette gap (n - 1,) of each face, and
        their derivatives in the pressures of the face's lower and upper nodes."""
        case, Db = self.case, self.case.P.boundary_layer
        if case.faces == 'harmonic':
            sg = segment(h[:-1], h[1:], Db)
            df_lo = dh[:-1] * sg.dG[0] / (12.0 * case.mu)
            df_hi = dh[1:] * sg.dG[1] / (12.0 * case.mu)
            derivatives = (df_lo, df_hi, dh[:-1] * sg.dH[0], dh[1:] * sg.dH[1])
            return sg.G / (12.0 * case.mu), sg.H, derivatives
        f, df = h**3 / (12.0 * case.mu), 3.0 * h**2 * dh / (12.0 * case.mu)
        derivatives = (0.5 * df[:-1], 0.5 * df[1:], 0.5 * dh[:-1], 0.5 * dh[1:])
        return 0.5 * (f[1:] + f[:-1]), 0.5 * (h[1:] + h[:-1]), derivatives

    def upwind(self, r: Array) -> Array:
        """The film fraction ``1 - r`` of each face's upwind node, (n - 1,), for the cavity
        fraction ``r`` (n,) with the ends: the lower node's where ``U >= 0``, else the
        upper one's."""
        return 1.0 - (r[:-1] if self.U >= 0.0 else r[1:])

    def fluxes(self, p: Array, h: Array, dh: Array, r: Array) -> Array:
        """The volume flux through each face, (n - 1,) m^2/s, towards larger x, for the
        pressure ``p``, the film ``h`` with ``dh/dp`` and the cavity fraction ``r``, (n,)
        each with the ends: Poiseuille and Couette (:meth:`balance`'s fluxes)."""
        f_face, h_face, _ = self.faces(h, dh)
        return self._flux(f_face, h_face, np.diff(p) / self.dx, self.upwind(r))

    def _flux(self, f_face: Array, h_face: Array, grad: Array, up: Array) -> Array:
        """The face fluxes of the face coefficients, the pressure gradient and the upwind
        film fractions, (n - 1,) each."""
        return np.asarray(-f_face * grad + 0.5 * self.U * h_face * up)

    def balance(self, p_in: Array, r_in: Array) -> tuple[Array, sp.spmatrix, sp.spmatrix]:
        """The mass balance of the inner nodes over the step, (m,) m^2/s, and its Jacobians
        in p (m, m) and in r (m, m), for the inner pressures ``p_in`` (m,) Pa and cavity
        fractions ``r_in`` (m,) (:data:`solver.cavitation.fbns.Balance`)."""
        dx, dt, before = self.dx, self.dt, self.before
        V = self.w[1:-1]  # control volumes of the inner nodes
        m = len(V)
        p, h, dh = self.film(p_in)
        r = np.concatenate([[0.0], r_in, [0.0]])
        U = self.U
        grad, up = np.diff(p) / dx, self.upwind(r)
        f_face, h_face, (df_lo, df_hi, dh_lo, dh_hi) = self.faces(h, dh)
        q = self._flux(f_face, h_face, grad, up)  # (n - 1,) face fluxes
        inner = slice(1, -1)
        M = q[1:] - q[:-1] + V * (h[inner] * (1.0 - r[inner]) - before) / dt
        dq_lo = f_face / dx - df_lo * grad + 0.5 * U * dh_lo * up
        dq_hi = -f_face / dx - df_hi * grad + 0.5 * U * dh_hi * up
        main = dq_lo[1:] - dq_hi[:-1] + V * (1.0 - r[inner]) * dh[inner] / dt
        Jp = sp.diags([-dq_lo[1:-1], main, dq_hi[1:-1]], [-1, 0, 1], shape=(m, m), format='csc')
        dq_r = -0.5 * U * h_face  # through a face, per film fraction of its upwind node
        if U >= 0.0:  # face i + 1/2 upwind of node i: its own right face, its left neighbour's
            diagonals, offsets = [-dq_r[1:-1], dq_r[1:] - V * h[inner] / dt], [-1, 0]
        else:  # its own left face, its right neighbour's
            diagonals, offsets = [-dq_r[:-1] - V * h[inner] / dt, dq_r[1:-1]], [0, 1]
        Jr = sp.diags(diagonals, offsets, shape=(m, m), format='csc')
        return M, Jp, Jr

    def project(self, p_in: Array, r_in: Array) -> Callable[[Array], Array]:
        """The projection of the trial points ``(p, r)`` stacked, (2 m,), made at the iterate
        ``p_in`` (m,) Pa, ``r_in`` (m,): p >= 0, and at most just past its switch at a node
        in contact at the iterate (:func:`solver.newton.held_at_switch`); r in [0, 1]."""
        k, Db = self.case.P.k_d, self.case.P.boundary_layer
        m = len(self.switch)
        open_ = (self.hg[1:-1] + k * p_in) > Db
        switch = self.switch

        def bounded(z: Array) -> Array:
            out = z.copy()
            out[:m] = np.clip(held_at_switch(z[:m], open_, switch), 0.0, None)
            out[m:] = np.clip(z[m:], 0.0, 1.0)
            return out

        return bounded


def march(
    case: Plateau,
    n: int,
    dt: float,
    steps: int,
    tol: float = 1e-10,
    x: Array | None = None,
) -> Loads:
    """``steps`` backward-Euler steps of ``dt`` s on ``n`` evenly spaced nodes from the
    drained start; or on the nodes ``x`` (ascending, from 0 to pi R: e.g. :func:`edge_graded`),
    whose control volumes reach half way to each neighbour."""
    if x is not None:
        n = len(x)
    if n < 5 or steps < 1 or not dt > 0:
        msg = f'plateau march n = {n}, dt = {dt!r}, steps = {steps}: need n >= 5, dt > 0'
        raise ParameterError(msg)
    P = case.P
    k, Db = P.k_d, P.boundary_layer
    x = np.linspace(0.0, np.pi * P.cup_radius, n) if x is None else np.asarray(x, dtype=float)
    if np.any(np.diff(x) <= 0):
        msg = 'plateau march: the nodes x must ascend'
        raise ParameterError(msg)
    dx = np.diff(x)  # (n - 1,) face spacings
    w = np.concatenate([[0.5 * dx[0]], 0.5 * (dx[1:] + dx[:-1]), [0.5 * dx[-1]]])
    hg = case.gap(x)
    m = n - 2
    switch = np.maximum((Db - hg[1:-1]) / k, 0.0)
    p0 = switch.copy()  # h0 at Delta_b in the plateau
    before = np.maximum(hg[1:-1] + k * p0, Db)  # a full film at rest
    cut = Cut(case, case.U, dt, dx, w, hg, switch, before)
    r0 = np.zeros(m)
    sol: Solution | None = None
    for _ in range(steps):
        sol = fb_solve(
            cut.balance, p0, r0, 1e6, 0.5 * case.U * P.clearance, tol=tol, project=cut.project
        )
        p0, r0 = sol.p, sol.r
        cut.before = cut.film(p0)[1][1:-1] * (1.0 - r0)
    assert sol is not None
    p, h, _ = cut.film(sol.p)
    p_c = np.maximum(0.0, Db - (hg + k * p)) / k
    wear = float(np.sum(w * (h / P.roughness) ** (-P.alpha_w) * (p + p_c)))
    return Loads(float(np.sum(w * p)), float(np.sum(w * p_c)), wear, float(np.mean(sol.r > 0)))
