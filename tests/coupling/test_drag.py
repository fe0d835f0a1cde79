"""Drag on a fixed disk in a periodic box (square array of cylinders) under a body force.

Steady state: the momentum the body force puts into the fluid nodes each step, g N_fluid, leaves
through the disk's links, so the momentum-exchange drag must equal it. The drag coefficient is
compared with the square-array result of Sangani & Acrivos (1982, extending Hasimoto 1959),

    F / (mu U) = 4 pi / (-1/2 ln c - 0.738 + c - 0.887 c^2 + 2.039 c^3),

with c = pi r_h^2 / L^2 and U the superficial velocity (cell average). Their F is driven by a
pressure gradient G and includes the form force G pi r_h^2 on the cylinder (F = G L^2); a body
force on the fluid alone gives the same flow with F_body = G L^2 (1 - c), so we compare
F / (1 - c).

Measured here (tau = 1, MRT with Lambda = 3/16, gap = 1 node, L = 4 d):

    d/dx   r_h   F/(mu U)/(1-c)   Sangani-Acrivos   deviation
      8    3.0       12.09            11.60           +4.3 %
     16    7.0       13.55            13.38           +1.2 %
     32   15.0       14.51            14.36           +1.0 %   (70 000 steps, not run here)
"""
import pytest

from simulator.studies.fluid_convergence import sangani_acrivos, steady_drag

# The set-up (body force g keeping U ~ 1e-3, 10 relaxation times L^2 / (K nu)) is the
# convergence study's, simulator.studies.fluid_convergence.steady_drag.


@pytest.mark.parametrize("d", [8, 16])
def test_drag_balances_the_body_force_and_approaches_the_square_array_result(d):
    drag, body, mu_u, c = steady_drag(d)
    # Balance: exact in steady state; what remains is the transient (< 1e-4, see steady_drag).
    assert abs(drag[0] / body - 1) < 1e-3
    assert abs(drag[1]) < 1e-10 * body  # the disk is centred: no lift by symmetry
    k = drag[0] / mu_u / (1 - c)
    print(f"d/dx={d}: F={drag[0]:.6e}, g N_fluid={body:.6e}, F/(mu U)/(1-c)={k:.4f}, "
          f"Sangani-Acrivos={sangani_acrivos(c):.4f}")
    # A staircase disk's effective radius differs from r_h by a fraction of a node, dr, which
    # moves K by dK/K = dr / (r_h * denominator) ~ dr / r_h (denominator ~ 1 here): a fifth of
    # a node gives 6 % at d = 8 (r_h = 3) and 3 % at d = 16 (r_h = 7).
    tol = {8: 0.06, 16: 0.03}[d]
    assert abs(k / sangani_acrivos(c) - 1) < tol
