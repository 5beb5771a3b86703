# Five-link haptic device: the built-in `paper-fit` parameter set (`--params paper-fit`), the parameters the
# paper does not print fitted, within physical bounds, to the figures it does print. It overrides only the
# keys below; every other value is default_parameters.yaml's. docs/paper_fit.md says what each figure
# needs and why most five-link figures are out of reach of the fitted values.
#
# Every fitted value is tagged `[fit] FIGURE` (the figure it serves) and `[bounds LOW, HIGH]` (the
# physical range it was searched in, with why beside it). Values that follow from a fitted one by the
# default file's own construction are tagged `[fit] FIGURE, derived from KEY` with the bounds that follow.
#
# Procedure: `python -m hapticsim.diagrams.studies.paper_fit.five_link` (diagrams/studies/paper_fit/five_link.py):
# a bounded scalar search (scipy.optimize.minimize_scalar, method "bounded") of M_G over its bounds,
# minimizing (peak - 1.5 N)^2 where peak is the tared parasitic peak of the scenario
# five-link-parasitic-force, case none (`hapticsim experiment parasitic-force --params FILE`, "cases" ->
# "none" -> "peak_N"); L_ac and link A's inertias follow M_G as in default_parameters.yaml (tube of 0.15 kg
# centred at 0.155 m, radius 12 mm; gripper a 25 mm-radius sphere at the tip, L3). The search ends at the
# lower bound (0.0307 kg, within the search's 2 g tolerance of 0.03 kg): with the lightest physical gripper
# the peak is 2.51 N (defaults: 2.97 N; dynamics case 2.15 N, defaults 2.66 N), because most of it is the
# onset of the joints' friction (the scenario's [fit] 0.33 N*m per joint, which gives the paper's 0.8 N
# tail), not the handle's inertia. The figure is not reached; the value is the nearest physical one.

M_G: 0.0307             # kg [fit] Fig. 10 (a) parasitic peak 1.5 N [bounds 0.03, 0.20] a 20 mm handle on a small bearing (30 g) up to a handle with a switch block (200 g)
L_ac: 0.1813            # m [fit] Fig. 10 (a), derived from M_G [bounds 0.1808, 0.2436] the combined centre of mass of the tube (0.155 m) and the gripper at the tip (0.31 m), M_G at its bounds
I_xxA: 1.82e-3          # kg*m^2 [fit] Fig. 10 (a), derived from M_G [bounds 1.81e-3, 3.31e-3] tube and gripper about their combined centre, M_G at its bounds
I_yyA: 2.93e-5          # kg*m^2 [fit] Fig. 10 (a), derived from M_G [bounds 2.91e-5, 7.16e-5] the tube's axial m r^2 and the sphere's 2/5 m r^2, M_G at its bounds
I_zzA: 1.82e-3          # kg*m^2 [fit] Fig. 10 (a), derived from M_G [bounds 1.81e-3, 3.31e-3] as I_xxA
