"""Samples for tests: random configurations inside the joint limits, randomized valid devices."""

import copy

import numpy as np


def random_configurations(params, count, seed=0, margin=0.02):
    """Uniform samples of theta inside the joint limits (rejection on the theta2 - theta3 limit)."""
    rng = np.random.default_rng(seed)
    limits = params.joint_limits()
    out = []
    while len(out) < count:
        theta = np.array([rng.uniform(lo + margin, hi - margin) for lo, hi in
                          (limits["theta1"], limits["theta2"], limits["theta3"])])
        lo, hi = limits["theta2 - theta3"]
        if lo + margin <= theta[1] - theta[2] <= hi - margin:
            out.append(theta)
    return out


def randomized_parameters(params, seed):
    """Another physically valid device: every length, mass and offset changed, inertias of random boxes."""
    rng = np.random.default_rng(seed)
    p = copy.deepcopy(params)
    for name in ("L1", "L2", "L3", "d", "M_G", "M_Ar", "M_B", "M_BC", "M_Cr", "M_BD", "M_Dr", "M_E"):
        setattr(p, name, getattr(p, name) * rng.uniform(0.5, 1.5))
    p.L3 = max(p.L3, 1.5 * p.L2)
    for name in ("L_ac", "L_bc", "L_cc", "L_dc", "L_ec"):
        setattr(p, name, rng.uniform(-0.15, 0.35))
    for link in "ABCDE":
        a, b, c = rng.uniform(0.01, 0.3, 3)
        m = rng.uniform(0.1, 1.0)
        setattr(p, f"I_xx{link}", m * (b * b + c * c) / 12)
        setattr(p, f"I_yy{link}", m * (a * a + c * c) / 12)
        setattr(p, f"I_zz{link}", m * (a * a + b * b) / 12)
    return p.validate("randomized parameters")
