# Five-link haptic device: the built-in `paper-fit` parameter set (`--params paper-fit`), the parameters the
# paper does not print fitted, within physical bounds, to the figures it does print. It overrides only the
# keys below; every other value is default_parameters.yaml's. docs/paper_fit.md says what each figure
# needs and why most five-link figures are out of reach of the fitted values.
#
# Every fitted value is tagged `[fit] FIGURE` (the figure it serves) and `[bounds LOW, HIGH]` (the
# physical range it was searched in, with why beside it). Values that follow from a fitted one by the
# default file's own construction are tagged `[fit] FIGURE, derived from KEY` with the bounds that follow.
#
# Procedure: `python -m hapticsim.diagrams.studies.paper_fit.five_link` (diagrams/studies/paper_fit/five_link.py),
# which fits these masses together with the settings of the scenario five-link-parasitic-force-paper-fit
# (builtin_scenarios.yaml: the joints' Coulomb friction, the encoders, the stage's jerk time, the friction
# estimate) to Fig. 10: least squares (scipy.optimize.least_squares, "trf", bounded) of the relative errors of
# the peaks 1.5 N (none) and 1.0 N (dynamics) and the tails 0.8 N (both), one simulated run per case, over
# M_G, M_Ar and the two friction levels, at each point of a grid of encoder resolutions and jerk times; then
# a scalar search of the friction estimate for the 0.4 N tail. L_ac and link A's inertias follow M_G and M_Ar
# as in default_parameters.yaml (tube centred at 0.155 m, radius 12 mm; gripper a 25 mm-radius sphere at the
# tip, L3); link B is the same tube over L1, uniform. Both masses end near their lower bounds (M_G 3 g above its,
# M_Ar 1 g): the peak's inertial part, the mass along x (0.146 kg here, 0.313 kg with the defaults) times
# 5 m/s^2, is 0.73 N, and the friction at the start of the drag brings it to the paper's 1.5 N.
# With `hapticsim experiment parasitic-force --scenario five-link-parasitic-force-paper-fit`: peaks 1.51 N
# (none) and 1.07 N (dynamics), tails 0.79, 0.79 and 0.40 N. With the default scenario's settings
# (`--params paper-fit`): peaks 2.11 and 1.81 N, tails 0.80 and 0.10 N.

M_G: 0.0332             # kg [fit] Fig. 10 (a), (b) parasitic peaks 1.5 and 1.0 N [bounds 0.03, 0.20] a 20 mm handle on a small bearing (30 g) up to a handle with a switch block (200 g)
M_Ar: 0.0507            # kg [fit] Fig. 10 (a), (b) parasitic peaks 1.5 and 1.0 N [bounds 0.05, 0.20] link A's tube over its 0.31 m, from a 20 x 1 mm aluminium tube (0.16 kg/m, 16 MPa at 14 N on the handle) to a 25 x 3.5 mm one (0.65 kg/m)
L_ac: 0.2163            # m [fit] Fig. 10 (a), (b), derived from M_G and M_Ar [bounds 0.1752, 0.2790] the combined centre of mass of the tube (0.155 m) and the gripper at the tip (0.31 m), the masses at their bounds
I_xxA: 8.96e-4          # kg*m^2 [fit] Fig. 10 (a), (b), derived from M_G and M_Ar [bounds 8.58e-4, 4.06e-3] tube and gripper about their combined centre, the masses at their bounds
I_yyA: 1.56e-5          # kg*m^2 [fit] Fig. 10 (a), (b), derived from M_G and M_Ar [bounds 1.47e-5, 7.88e-5] the tube's axial m r^2 and the sphere's 2/5 m r^2, the masses at their bounds
I_zzA: 8.96e-4          # kg*m^2 [fit] Fig. 10 (a), (b), derived from M_G and M_Ar [bounds 8.58e-4, 4.06e-3] as I_xxA
M_B: 0.0572             # kg [fit] Fig. 10 (a), (b), derived from M_Ar [bounds 0.0564, 0.2259] link B is the same tube over its 0.35 m (M_Ar L1 / L3)
I_xxB: 5.84e-4          # kg*m^2 [fit] Fig. 10 (a), (b), derived from M_Ar [bounds 5.76e-4, 2.31e-3] a uniform tube, M_B L1^2 / 12, M_Ar at its bounds
I_yyB: 8.24e-6          # kg*m^2 [fit] Fig. 10 (a), (b), derived from M_Ar [bounds 8.12e-6, 3.26e-5] the tube's axial M_B r^2 (r = 12 mm), M_Ar at its bounds
I_zzB: 5.84e-4          # kg*m^2 [fit] Fig. 10 (a), (b), derived from M_Ar [bounds 5.76e-4, 2.31e-3] as I_xxB
