#!/usr/bin/env python3
"""Stability of the converged interface sub-iterations, one structure mode at a time
(docs/theory-coupling.md section 10). Not a test: the model behind the choice of
[coupling] aitken_interface, printed as the table of the docs.

usage: added_mass_modes.py

One mode of the structure: mass 1, frequency 1 (so the fluid step dt is the
phase theta = omega dt), coupled to the water's added mass mu = m_A / m. The
incompressible PPE gives the step's load F = -mu (u_if - w) / dt: the fluid at
the interface is accelerated within the step from w (the interface velocity it
was given at the last step) to u_if. Converged sub-iterations make u_if the
fixed point of the structure's answer to F over the step, held constant:
  'end':  u_if = u^{n+1}, the structure's end-of-step velocity;
  'mean': u_if = (x^{n+1} - x^n) / dt, its mean velocity over the step.
The structure's step: 'exact' (what the sub-cycled symplectic integrator and an
adaptive ARKODE step converge to: the mode resolved within the fluid step) or
'newmark' (average acceleration over the whole step, a^n from the same load).
State (x, u, w); the spectral radius of the step's 3x3 matrix > 1 is growth.

Result (2026-12-15): end + exact grows for every mode with theta > pi, for any
mu > 0 (1.34 per step at mu = 0.5, 3.0 at mu = 2, ~10^3 at mu = 4.6-21); mean +
exact, end + newmark and mean + newmark stay at radius 1 for every theta and mu
tried. Why: over a step with a held load the mode's end velocity answers the
load with the gain (dt/m) sin(theta)/theta, negative for pi < theta < 2 pi; its
displacement answers with (dt/m) (1 - cos theta)/theta^2 >= 0, and Newmark's end
velocity with (dt/m)/(1 + theta^2/4) > 0."""
import math


def solid_step(x0, u0, force, dt, solid):
    if solid == "exact":
        c, s = math.cos(dt), math.sin(dt)
        return x0 * c + u0 * s + force * (1 - c), -x0 * s + u0 * c + force * s
    a0 = force - x0  # Newmark beta = 1/4, gamma = 1/2, self-starting
    x1 = (x0 + dt * u0 + dt * dt / 4 * (a0 + force)) / (1 + dt * dt / 4)
    return x1, u0 + dt / 2 * (a0 + force - x1)


def step_matrix(theta, mu, interface, solid):
    dt, cols = theta, []
    for x0, u0, w0 in ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)):
        def seen(force):
            x1, u1 = solid_step(x0, u0, force, dt, solid)
            return u1 if interface == "end" else (x1 - x0) / dt
        free = seen(0.0)
        gain = seen(1.0) - free  # the map is affine in the load
        force = -mu * (free - w0) / dt / (1 + mu * gain / dt)  # the fixed point
        x1, u1 = solid_step(x0, u0, force, dt, solid)
        cols.append((x1, u1, free + gain * force))
    return [[cols[j][i] for j in range(3)] for i in range(3)]


def spectral_radius(m):
    """Largest |root| of det(l I - M) (Durand-Kerner on the cubic)."""
    tr = m[0][0] + m[1][1] + m[2][2]
    c2 = sum(m[i][i] * m[j][j] - m[i][j] * m[j][i] for i, j in ((0, 1), (0, 2), (1, 2)))
    det = (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
           + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]))
    poly = lambda z: ((z - tr) * z + c2) * z - det
    r = [complex(0.4, 0.9) ** k for k in range(3)]
    for _ in range(500):
        r = [r[i] - poly(r[i]) / ((r[i] - r[(i + 1) % 3]) * (r[i] - r[(i + 2) % 3])) for i in range(3)]
    return max(abs(z) for z in r)


def main():
    mus = (0.5, 2.0, 4.6, 7.0, 21.0, 100.0)
    thetas = [0.01 * k for k in range(1, 2000)]  # omega dt up to 20
    print("largest spectral radius over omega dt in (0, 20], per m_A/m")
    print("| solid step | interface | " + " | ".join(f"m_A/m = {mu:g}" for mu in mus) + " |")
    print("|---|---|" + "---|" * len(mus))
    for solid in ("exact", "newmark"):
        for interface in ("end", "mean"):
            cells = []
            for mu in mus:
                rad, at = max((spectral_radius(step_matrix(t, mu, interface, solid)), t) for t in thetas)
                cells.append(f"{rad:.4g}" + (f" (omega dt {at:.2f})" if rad > 1 + 1e-6 else ""))
            print(f"| {solid} | {interface} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
