#!/usr/bin/python3
"""Continuum reference for benchmarks/pd/cantilever: the same clamped block (x 0.45-0.55, y 0-0.2, z -0.2..0.2 m,
E = 1e4 Pa, nu = 0.4), fixed at y = 0, under a uniform body force of total F in +x, solved as 3-D linear
elasticity with triquadratic (27-node) hexahedra on half of the block (symmetry plane z = 0), on a sequence of
meshes, with Richardson extrapolation. Prints the mean x-displacement of the cross-section y = 0.15 (the
quantity `cantilever` reports as "section mean") and the displacement at the probe (0.45, 0.15, 0.15), with
Timoshenko beam theory beside it. Independent of the PD code (its own mesh, shape functions and solver).

Usage: cantilever_fe.py [--force F] [--levels 1 2 4]   (level m: 2m x 4m x 4m elements on the half block)
"""
import argparse
import time

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

E, NU, H, L, B = 1e4, 0.4, 0.1, 0.2, 0.4


def timoshenko(F, s, E_=E):
    q, I, A, G = F / L, B * H ** 3 / 12, B * H, E / (2 * (1 + NU))
    return q * s * s * (6 * L * L - 4 * L * s + s * s) / (24 * E_ * I) + q * (L * s - s * s / 2) / (5 / 6 * G * A)


def shape1(t):  # 1-D quadratic Lagrange on nodes -1, 0, 1 and derivatives
    return np.array([t * (t - 1) / 2, 1 - t * t, t * (t + 1) / 2]), np.array([t - 0.5, -2 * t, t + 0.5])


def element_stiffness(hx, hy, hz):
    lam, mu = E * NU / ((1 + NU) * (1 - 2 * NU)), E / (2 * (1 + NU))
    D = np.full((3, 3), lam) + 2 * mu * np.eye(3)
    D = np.block([[D, np.zeros((3, 3))], [np.zeros((3, 3)), mu * np.eye(3)]])
    g, wg = np.polynomial.legendre.leggauss(3)
    K = np.zeros((81, 81))
    jac = np.array([hx / 2, hy / 2, hz / 2])
    for a, wa in zip(g, wg):
        for b, wb in zip(g, wg):
            for c, wc in zip(g, wg):
                Na, da = shape1(a)
                Nb, db = shape1(b)
                Nc, dc = shape1(c)
                # node (i, j, k) -> 9 i + 3 j + k
                dN = np.stack([np.einsum("i,j,k->ijk", da, Nb, Nc).ravel() / jac[0],
                               np.einsum("i,j,k->ijk", Na, db, Nc).ravel() / jac[1],
                               np.einsum("i,j,k->ijk", Na, Nb, dc).ravel() / jac[2]])
                Bm = np.zeros((6, 81))
                Bm[0, 0::3], Bm[1, 1::3], Bm[2, 2::3] = dN[0], dN[1], dN[2]
                Bm[3, 0::3], Bm[3, 1::3] = dN[1], dN[0]
                Bm[4, 1::3], Bm[4, 2::3] = dN[2], dN[1]
                Bm[5, 0::3], Bm[5, 2::3] = dN[2], dN[0]
                K += Bm.T @ D @ Bm * wa * wb * wc * np.prod(jac)
    return K


def solve(level, F):
    ex, ey, ez = 2 * level, 4 * level, 4 * level  # elements in x (thickness), y (length), z (half width)
    hx, hy, hz = H / ex, L / ey, (B / 2) / ez
    nx, ny, nz = 2 * ex + 1, 2 * ey + 1, 2 * ez + 1  # nodes
    node = lambda i, j, k: (i * ny + j) * nz + k
    Ke = element_stiffness(hx, hy, hz)
    # body force: consistent nodal loads of a uniform density b, b = F / V (whole block)
    b = F / (H * L * B)
    g, wg = np.polynomial.legendre.leggauss(3)
    fe = np.zeros(27)
    for a, wa in zip(g, wg):
        for bb, wb in zip(g, wg):
            for c, wc in zip(g, wg):
                fe += np.einsum("i,j,k->ijk", shape1(a)[0], shape1(bb)[0], shape1(c)[0]).ravel() * wa * wb * wc
    fe *= b * hx * hy * hz / 8
    rows, cols, vals = [], [], []
    f = np.zeros(3 * nx * ny * nz)
    loc = np.array([[i, j, k] for i in range(3) for j in range(3) for k in range(3)])
    for I in range(ex):
        for J in range(ey):
            for K in range(ez):
                ids = np.array([node(2 * I + i, 2 * J + j, 2 * K + k) for i, j, k in loc])
                dofs = (3 * ids[:, None] + np.arange(3)).ravel()
                rows.append(np.repeat(dofs, 81))
                cols.append(np.tile(dofs, 81))
                vals.append(Ke.ravel())
                f[3 * ids] += fe
    A = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(f.size, f.size))
    fixed = np.zeros(f.size, bool)
    for i in range(nx):
        for k in range(nz):
            fixed[3 * node(i, 0, k): 3 * node(i, 0, k) + 3] = True  # clamp y = 0
    for i in range(nx):
        for j in range(ny):
            fixed[3 * node(i, j, 0) + 2] = True  # symmetry z = 0: u_z = 0
    free = ~fixed
    u = np.zeros(f.size)
    u[free] = spla.spsolve(A[free][:, free].tocsc(), f[free])
    ux = u[0::3].reshape(nx, ny, nz)
    # section mean at y = 0.15 (a node plane): Simpson weights of the quadratic elements in x and z
    j = int(round(0.15 / (hy / 2)))
    wx = np.zeros(nx)
    wz = np.zeros(nz)
    for e in range(ex):
        wx[2 * e: 2 * e + 3] += np.array([1, 4, 1]) * hx / 6
    for e in range(ez):
        wz[2 * e: 2 * e + 3] += np.array([1, 4, 1]) * hz / 6
    mean = wx @ ux[:, j, :] @ wz / (H * B / 2)
    probe = ux[0, j, int(round(0.15 / (hz / 2)))]
    return mean, probe, f.size


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--force", type=float, default=4.93)
    ap.add_argument("--levels", type=int, nargs="+", default=[1, 2, 4])
    a = ap.parse_args()
    print(f"3-D linear elasticity, 27-node hexahedra, half block, F = {a.force} N (Timoshenko {timoshenko(a.force, 0.15) * 1e3:.3f} mm)")
    print("| elements (half block) | dofs | section mean at y = 0.15 (mm) | probe ux (mm) | solve (s) |")
    print("|---|---|---|---|---|")
    res = []
    for lv in a.levels:
        t0 = time.time()
        m, p, n = solve(lv, a.force)
        res.append((lv, m, p))
        print(f"| {2 * lv} x {4 * lv} x {4 * lv} | {n} | {m * 1e3:.4f} | {p * 1e3:.4f} | {time.time() - t0:.1f} |")
    if len(res) >= 3:
        (l1, m1, p1), (l2, m2, p2), (l3, m3, p3) = res[-3:]
        r = l2 / l1
        order = np.log(abs((m1 - m2) / (m2 - m3))) / np.log(r) if m2 != m3 else float("inf")
        ext = m3 + (m3 - m2) / (r ** order - 1)
        print(f"observed order {order:.2f}; Richardson-extrapolated section mean {ext * 1e3:.4f} mm")
        pe = p3 + (p3 - p2) / (r ** order - 1)
        print(f"result section_mm={ext * 1e3:.4f} probe_mm={pe * 1e3:.4f} order={order:.2f}")


if __name__ == "__main__":
    main()
