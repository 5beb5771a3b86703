"""What the two papers publish: each figure hapticsim reproduces, with its unit and where it is printed.

One table per paper, keyed by a name that says what the figure is. The report's tables, the
experiments' "paper" entries and the tests read them from here, so a figure is written down once.
"""

from dataclasses import dataclass


@dataclass(frozen=True)
class Published:
    """One published figure."""

    value: float | tuple[float, ...] | None  # in `unit`; None where the paper describes without a number
    unit: str  # SI, or "%" for a relative change (negative: a reduction), "" for a count
    where: str  # section, figure or table of the paper
    printed: str  # the figure as the report shows it, with its unit and qualifiers ("> 8 N")


FIVE_LINK_TITLE = "Design of a new five-link haptic device considering its dynamics"
DELTA_TITLE = "Improving the Force Display of Haptic Device Based on Gravity Compensation for Surgical Robotics"

FIVE_LINK = {
    "workspace_m": Published((0.60, 0.30, 0.80), "m", "Section 4.1, Fig. 5", "60 x 30 x 80 cm"),
    "max_continuous_force_N": Published(14.0, "N", "Section 4.1, Fig. 6", "14 N"),
    "max_manipulability_force_N": Published((5.0, 6.0), "N", "Section 4.1", "5-6 N per direction"),
    "bandwidth_Hz": Published(70.0, "Hz", "Section 4.1, Fig. 7 (y)", "70 Hz (y)"),
    "force_resolution_N": Published(0.007, "N", "Section 4.1, Fig. 8 (y)", "0.007 N (y)"),
    "parasitic_peak_none_N": Published(1.5, "N", "Section 4.2, Fig. 10 (a)", "1.5 N"),
    "parasitic_tail_none_N": Published(0.8, "N", "Section 4.2, Fig. 10 (a)", "0.8 N"),
    "parasitic_peak_dynamics_N": Published(1.0, "N", "Section 4.2, Fig. 10 (b)", "1.0 N"),
    # "Coulomb friction force remains same" as in (a)
    "parasitic_tail_dynamics_N": Published(0.8, "N", "Section 4.2, Fig. 10 (b)", "0.8 N"),
    "parasitic_tail_dynamics_coulomb_N": Published(0.4, "N", "Section 4.2, Fig. 10 (c)", "0.4 N"),
    "parasitic_ringing_dynamics_coulomb": Published(None, "", "Section 4.2, Fig. 10 (c)",
                                                    "appears (blamed on measurement delay)"),
}

DELTA = {
    "passive_torque_reduction_percent": Published(-79.98, "%", "Section 3.2, Fig. 5 (simulation)", "-79.98 %"),
    "passive_f_n_N": Published(3.20, "N", "Section 3.2, Fig. 5", "3.20 N"),
    "grid_threshold_N": Published(0.1, "N", "Section 4.2, Fig. 8", "0.1 N"),
    "grid_spacing_m": Published(0.02, "m", "Section 4.2, Fig. 8", "20 mm"),
    "grid_max_deviation_N": Published(0.097, "N", "Section 4.2, Fig. 8", "0.097 N"),
    "grid_vertices": Published(3023, "", "Section 4.2", "3023 vertices"),
    "counterweight_kg": Published(0.32, "kg", "Section 5", "0.32 kg"),
    "calibrated_torque_reduction_percent": Published(-45.43, "%", "Section 5, Fig. 10", "-45.43 %"),
    "none_max_z_force_N": Published(8.0, "N", "Section 5, Fig. 11", "> 8 N"),
    "passive_z_force_reduction_percent": Published(-41.96, "%", "Section 5, Fig. 11", "-41.96 %"),
    "combined_z_force_reduction_percent": Published(-94.98, "%", "Section 5, Fig. 11", "-94.98 %"),
    "combined_max_z_force_N": Published(0.49, "N", "Section 5, Fig. 11", "< 0.49 N"),
    "force_display_command_N": Published(6.0, "N", "Section 5, Fig. 12", "6 N"),
    "force_display_deviation_N": Published(0.6, "N", "Section 5, Fig. 12", "< 0.6 N"),
}

