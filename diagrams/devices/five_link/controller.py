"""The five-link device's force-control diagram: the generic chain (diagrams/control/force_controller.py) with
T = J(theta)^T and the five-link model's N, M and C theta_dot."""

from pydrake.systems.framework import Diagram

from hapticsim.diagrams.control.config import ControllerConfig
from hapticsim.diagrams.control.force_controller import (
    DESIRED_FORCE,
    FAULT,
    FastModelSystems,
    make_force_controller,
)
from hapticsim.diagrams.control.grid_gravity import grid_gravity_compensator
from hapticsim.diagrams.devices.five_link.model import FiveLinkModel
from hapticsim.diagrams.devices.five_link.parameters import FiveLinkParameters
from hapticsim.systems.compensation.tree_dynamics import TreeModelCompensator
from hapticsim.systems.control.plant_kinematics import PlantForceRendering, PlantHandleSpeed

__all__ = ["DESIRED_FORCE", "FAULT", "make_five_link_controller"]

# The supervisor's defaults (docs/safety.md). Force: above the Fig. 6 force sweep, which commands up to
# twice each axis's saturation limit (25 N along y), so the paper's evaluation runs unclamped; the
# paper's best continuous force is 14 N. Speed: above the free fall's 2.1 m/s (five-link-free-fall).
FORCE_LIMIT_N = 30.0
SPEED_LIMIT_M_S = 3.0


def make_five_link_controller(
    params: FiveLinkParameters, config: ControllerConfig, model: FiveLinkModel | None = None, *,
    supervised: bool = True,
) -> Diagram:
    """Inputs encoder_angle (3, rad), desired_force (3, N, base frame); outputs motor_current (3, A), fault.

    supervised: as make_force_controller's (False: no safety layer, for `hapticsim bench` alone)."""
    model = model or FiveLinkModel(params)
    grid = grid_gravity_compensator(config, "five-link", params, passive=False, num_motors=3,
                                    position_of=model.handle_position,
                                    force_to_torque=lambda theta: model.jacobian(theta).T,
                                    model_gravity=model.gravity_torque)
    return make_force_controller(
        "five_link_controller", config, num_motors=3,
        force_to_torque=lambda theta: model.jacobian(theta).T,
        gravity_torque=model.gravity_torque, mass_matrix=model.mass_matrix, coriolis=model.coriolis,
        reflected_inertia=model.rotor_inertia_reflected(), torque_constant=params.K, gear_ratio=params.G,
        grid_gravity=grid, force_limit_N=FORCE_LIMIT_N, speed_limit_m_s=SPEED_LIMIT_M_S,
        fast_model=_fast_model(model), supervised=supervised,
    )


def _fast_model(model: FiveLinkModel) -> FastModelSystems:
    """The model's terms in C++ on its tree plant: the parallelogram's closure q = A theta is linear, so
    J = J_tree A and the dynamics are A^T of the tree's (plant_kinematics.py, tree_dynamics.py); every
    finite reading has a configuration."""
    plant, handle, A = model.plant, model.elements.handle, model.closure

    def compensation(gravity, inertia, coriolis):
        return TreeModelCompensator(plant, A, gravity=gravity, inertia=inertia, coriolis_term=coriolis,
                                    reflected_inertia=model.rotor_inertia_reflected())

    return FastModelSystems(rendering=PlantForceRendering(plant, handle, A), model_compensation=compensation,
                            handle_speed=PlantHandleSpeed(plant, handle, A), every_finite_reading=True)
