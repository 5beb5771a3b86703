"""The delta device's force-control diagram: the generic chain with T = (J_a^T)^+ and the projected
statics M_a of eq. (11) as its gravity compensation (four motors, three forces)."""

from pydrake.systems.framework import Diagram

from hapticsim.diagrams.control.config import ControllerConfig
from hapticsim.diagrams.control.force_controller import make_force_controller
from hapticsim.diagrams.control.grid_gravity import grid_gravity_compensator
from hapticsim.diagrams.devices.delta.model import DeltaModel
from hapticsim.diagrams.devices.delta.parameters import DeltaParameters

# The supervisor's defaults (docs/safety.md). Force: above the force display's 6 N and the 8 N the
# uncompensated platform weighs on the hand (the delta paper's experiments). Speed: far above the
# operator's hand paths (below 0.1 m/s), as the five-link device's.
FORCE_LIMIT_N = 20.0
SPEED_LIMIT_M_S = 3.0


def make_delta_controller(params: DeltaParameters, config: ControllerConfig, model: DeltaModel | None = None) -> Diagram:
    """Inputs encoder_angle (4, rad: alpha1, beta1, alpha2, beta2), desired_force (3, N); outputs
    motor_current (4, A), fault. Gravity compensation only (from the model, or from the calibration grid
    config.gravity_grid): the delta model has no dynamics."""
    model = model or DeltaModel(params)
    grid = grid_gravity_compensator(config, "delta", params, passive=model.passive_force_N > 0, num_motors=4,
                                    position_of=model.platform_position, force_to_torque=model.force_to_torque,
                                    model_gravity=model.gravity_torque, has_passive_compensation=True)
    return make_force_controller(
        "delta_controller", config, num_motors=4, force_to_torque=model.force_to_torque,
        gravity_torque=model.gravity_torque, mass_matrix=None, coriolis=None,
        reflected_inertia=model.rotor_inertia_reflected(), torque_constant=model.torque_constant,
        gear_ratio=model.gear_ratio, grid_gravity=grid, force_limit_N=FORCE_LIMIT_N, speed_limit_m_s=SPEED_LIMIT_M_S,
    )
