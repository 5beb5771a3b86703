"""`hapticsim inspect five-link`: the device's kinematics and dynamics at one configuration."""

import numpy as np

from hapticsim.diagrams.devices.five_link.model import FiveLinkModel
from hapticsim.diagrams.devices.five_link.parameters import FiveLinkParameters


def inspect_five_link(params: FiveLinkParameters, q=None) -> dict:
    """Everything `inspect` reports, as plain JSON-ready values; q defaults to the home configuration.

    A q outside the joint limits is refused, naming the limits it breaks.
    """
    q = params.home_configuration() if q is None else np.asarray(q, dtype=float)
    violations = params.limit_violations(q)
    if violations:
        raise ValueError("q outside the joint limits: " + "; ".join(violations))
    model = FiveLinkModel(params)
    return {
        "q": q.tolist(),
        "handle_position_m": model.handle_position(q).tolist(),
        "jacobian": model.jacobian(q).tolist(),
        "gravity_torque_Nm": model.gravity_torque(q).tolist(),
        "mass_matrix": model.mass_matrix(q).tolist(),
        "rotor_inertia_reflected": model.rotor_inertia_reflected().tolist(),
        "parameters": params.as_symbol_dict(),
    }


def format_inspection(report: dict) -> str:
    """A readable table of an inspect_five_link() report."""

    def vec(values, fmt="{:+.5f}"):
        return "  ".join(fmt.format(v) for v in values)

    def mat(rows, indent):
        return ("\n" + " " * indent).join(vec(row) for row in rows)

    lines = [
        "five-link device",
        f"  q (rad)                       {vec(report['q'])}",
        f"  handle position (m)           {vec(report['handle_position_m'])}",
        f"  Jacobian dp/dq (m/rad)        {mat(report['jacobian'], 32)}",
        f"  gravity torque N (N*m)        {vec(report['gravity_torque_Nm'])}",
        f"  mass matrix, links (kg*m^2)   {mat(report['mass_matrix'], 32)}",
        f"  reflected rotor (kg*m^2)      {vec(report['rotor_inertia_reflected'])}",
        "  parameters:",
    ]
    for name, value in report["parameters"].items():
        lines.append(f"    {name:<28}{value}")
    return "\n".join(lines)
