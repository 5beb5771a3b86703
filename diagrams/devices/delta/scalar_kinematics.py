"""The delta kinematics of one configuration in scalar math, for the controller's 1 kHz path.

kinematics.py evaluates many configurations at once on numpy arrays; at one configuration per tick its
3-vectors and 3 x 3 matrices cost microseconds per operation. These are the same formulas
(kinematics.py's docstring has the conventions) in floats and tuples: a vector is a tuple (x, y, z), a
3 x 3 matrix a tuple of its three rows. A chain's frame is the tuple (cos theta_i, sin theta_i,
b_x, b_y, b_z) with b = C_i3 - (C_i1 - p): the platform point is then p = b + R_z(theta_i) v_i.
"""

import math

from hapticsim.diagrams.devices.delta import kinematics
from hapticsim.diagrams.devices.delta.parameters import DeltaParameters


def chain_frame(params: DeltaParameters, chain: int) -> tuple[float, float, float, float, float]:
    """(cos theta_i, sin theta_i, b_x, b_y, b_z) of chain i (1 or 2), b in m; the same floats as kinematics'."""
    R = kinematics.chain_rotation(params, chain)
    b = kinematics.chain_mount(params, chain) - kinematics.chain_offset(params, chain)
    return float(R[0, 0]), float(R[1, 0]), float(b[0]), float(b[1]), float(b[2])


def motor_sines(alpha: float, beta: float) -> tuple[float, float, float, float]:
    """(sin alpha, cos alpha, sin beta, cos beta): what a chain's formulas need of its motor angles (rad)."""
    return math.sin(alpha), math.cos(alpha), math.sin(beta), math.cos(beta)


def platform_point(frame, l1: float, l2: float, sines, gamma: float):
    """(p, dp/dgamma): the platform point chain i implies (m) and its derivative in gamma_i (m/rad).

    frame from chain_frame, l1 = l_C2C3, l2 = l_C1C2 (m), sines = motor_sines(alpha_i, beta_i).
    """
    c, s, bx, by, bz = frame
    sa, ca, sb, cb = sines
    sg, cg = math.sin(gamma), math.cos(gamma)
    vx, vy, vz = -l2 * sg, l1 * ca - l2 * cg * cb, l1 * sa - l2 * cg * sb
    dx, dy, dz = -l2 * cg, l2 * sg * cb, l2 * sg * sb
    return (bx + (c * vx - s * vy), by + (s * vx + c * vy), bz + vz), (c * dx - s * dy, s * dx + c * dy, dz)


def chain_B(frame, l1: float, l2: float, sines, gamma: float):
    """B_i = dC_i1/dq_i (m/rad, rows x, y, z; columns d/dalpha, d/dbeta, d/dgamma), as kinematics.chain_B."""
    c, s = frame[0], frame[1]
    sa, ca, sb, cb = sines
    sg, cg = math.sin(gamma), math.cos(gamma)
    # The chain-frame matrix: rows x, y, z of (d/dalpha, d/dbeta, d/dgamma).
    x0, x1, x2 = 0.0, 0.0, -l2 * cg
    y0, y1, y2 = -l1 * sa, l2 * cg * sb, l2 * sg * cb
    z0, z1, z2 = l1 * ca, -l2 * cg * cb, l2 * sg * sb
    return ((c * x0 - s * y0, c * x1 - s * y1, c * x2 - s * y2),
            (s * x0 + c * y0, s * x1 + c * y1, s * x2 + c * y2),
            (z0, z1, z2))


def inverse3(m):
    """The inverse of a 3 x 3 matrix (rows) by cofactors; ValueError if it is singular (det = 0)."""
    (a, b, c), (d, e, f), (g, h, i) = m
    A, B, C = e * i - f * h, f * g - d * i, d * h - e * g
    det = a * A + b * B + c * C
    if det == 0.0:
        raise ValueError("singular matrix")
    r = 1.0 / det
    return ((A * r, (c * h - b * i) * r, (b * f - c * e) * r),
            (B * r, (a * i - c * g) * r, (c * d - a * f) * r),
            (C * r, (b * g - a * h) * r, (a * e - b * d) * r))


def right_inverse_of_transpose(rows):
    """(J^T)^+ = J (J^T J)^-1 (a list of 4 rows) of a 4 x 3 J of full column rank given as its 4 rows:
    J^T (J^T)^+ = I, and (J^T)^+ F is the minimum-norm solution M of J^T M = F."""
    (ax, ay, az), (bx, by, bz), (cx, cy, cz), (dx, dy, dz) = rows
    n00 = ax * ax + bx * bx + cx * cx + dx * dx
    n01 = ax * ay + bx * by + cx * cy + dx * dy
    n02 = ax * az + bx * bz + cx * cz + dx * dz
    n11 = ay * ay + by * by + cy * cy + dy * dy
    n12 = ay * az + by * bz + cy * cz + dy * dz
    n22 = az * az + bz * bz + cz * cz + dz * dz
    (i00, i01, i02), (i10, i11, i12), (i20, i21, i22) = inverse3(((n00, n01, n02), (n01, n11, n12), (n02, n12, n22)))
    return [(x * i00 + y * i10 + z * i20, x * i01 + y * i11 + z * i21, x * i02 + y * i12 + z * i22)
            for x, y, z in rows]
