"""`hapticsim inspect delta`: the delta device's statics at one platform position."""

import dataclasses

import numpy as np

from hapticsim.diagrams.devices.delta.grid import workspace_grid
from hapticsim.diagrams.devices.delta.parameters import DeltaParameters
from hapticsim.diagrams.devices.delta.passive import PassiveDesign, compensated_motor_torques
from hapticsim.diagrams.devices.delta.statics import gravity_balance, potential_energies

HOME_GRID_SPACING = 0.02  # m


def home_position(params: DeltaParameters) -> np.ndarray:
    """The reachable 20 mm grid vertex nearest the workspace's centroid (m)."""
    grid = workspace_grid(params, HOME_GRID_SPACING)
    if grid.count == 0:
        raise ValueError("the delta device reaches no point of a 20 mm grid: check its parameters")
    centre = grid.points.mean(axis=0)
    return grid.points[np.argmin(np.linalg.norm(grid.points - centre, axis=1))].copy()


def inspect_delta(params: DeltaParameters, p=None, *, allow_unreachable: bool = False, passive: bool = False) -> dict:
    """Everything `inspect delta` reports, JSON-ready; p defaults to the home position.

    passive: with the counterweight mechanism, which pushes the platform up with the constant force
    f_n = counterweight_mass g / leverage: the motors then supply F_e - f_n e_z, and the counterweights'
    potential energy, -f_n z_e (they sink as the platform rises), joins the total.
    An unreachable p is refused unless allow_unreachable, in which case the report says
    "reachable": false and its pose-dependent fields are null.
    """
    p = home_position(params) if p is None else np.asarray(p, dtype=float)
    balance = gravity_balance(params, p)
    report = {
        "p_m": p.tolist(),
        "joint_angles_rad": None,
        "end_force_N": None,
        "motor_torque_Nm": None,
        "active_jacobian": None,
        "potential_energy_J": None,
        "reachable": balance is not None,
        "parameters": dataclasses.asdict(params),
    }
    if balance is None:
        if not allow_unreachable:
            raise ValueError(f"p = {p.tolist()} m is out of the delta device's reach (or its joint limits)")
        return report
    f_n = PassiveDesign.from_counterweight(params.counterweight_mass, params.leverage, params.g).f_n if passive else 0.0
    end_force = balance.F_e - np.array([0.0, 0.0, f_n])
    report.update(
        joint_angles_rad={f"chain{i + 1}": dict(zip(("alpha", "beta", "gamma"), map(float, balance.q[i])))
                          for i in range(2)},
        end_force_N=end_force.tolist(),
        motor_torque_Nm=compensated_motor_torques(params, balance.q, f_n).tolist(),
        active_jacobian=balance.J_a.tolist(),
        potential_energy_J=float(potential_energies(params, p).total - f_n * p[2]),
    )
    return report


def format_delta_inspection(report: dict) -> str:
    def vec(values):
        return "  ".join(f"{v:+.5f}" for v in values)

    lines = ["delta device", f"  platform position (m)        {vec(report['p_m'])}"]
    for chain, angles in report["joint_angles_rad"].items():
        lines.append(f"  {chain} alpha, beta, gamma (rad) {vec(angles.values())}")
    lines += [
        f"  end force F_e (N)            {vec(report['end_force_N'])}",
        f"  motor torques M_a (N*m)      {vec(report['motor_torque_Nm'])}",
        "  active Jacobian J_a (rad/m)  " + ("\n" + " " * 31).join(vec(r) for r in report["active_jacobian"]),
        f"  potential energy (J)         {report['potential_energy_J']:+.5f}",
    ]
    return "\n".join(lines)
