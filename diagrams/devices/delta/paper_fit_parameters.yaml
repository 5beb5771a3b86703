# Delta-like haptic device: the built-in `paper-fit` parameter set (`--params paper-fit`), the masses and
# centres of mass the paper does not print fitted, within physical bounds, to the figures it does print.
# It overrides only the keys below; every other value (kinematics, joint limits, motors, the prototype's
# 0.32 kg counterweight at leverage 2) is default_parameters.yaml's. docs/paper_fit.md says what each
# figure needs and which are out of reach.
#
# Every fitted value is tagged `[fit] FIGURES` (the figures it serves) and `[bounds LOW, HIGH]` (the
# physical range it was searched in, with why beside it).
#
# Procedure: `python -m hapticsim.diagrams.studies.paper_fit.delta` (diagrams/studies/paper_fit/delta.py):
# bounded least squares (scipy.optimize.least_squares, trust-region reflective, six starts: the defaults
# clipped to the bounds and five uniform random points) of the relative errors of four static
# figures, each computed from the statics (eqs. (10), (11)) over the 20 mm workspace grid (3046 vertices);
# then a second run from the best of them with a fifth target, the grid error of Fig. 8 (the largest
# interpolation error of the model calibration at 20 mm, as `hapticsim grid-study delta` computes it).
# What the five come out at with the values below:
#   Fig. 5   the f_n of least global maximum motor torque (dense scan of f_n)          3.20 N   -> 2.948 N
#   Fig. 5   the reduction of the global maximum motor torque at that f_n             -79.98 % -> -70.93 %
#   Fig. 10  the same reduction with the prototype's f_n = 0.32 kg g / 2 = 1.57 N     -45.43 % -> -44.02 %
#   Fig. 11  -f_n / the largest balancing z force along the operator's path            -41.96 % -> -36.03 %
#   Fig. 8   the model calibration's largest interpolation error on the 20 mm grid     0.097 N  -> 0.096 N
# The largest balancing z force along that path is 4.36 N (paper: > 8 N, not a target: with
# f_n = 1.57 N, -41.96 % needs 3.74 N, so the two cannot both hold; docs/paper_fit.md).

m_1:    0.1369   # kg [fit] Fig. 5 (f_n 3.20 N, -79.98 %), Fig. 10 (-45.43 %), Fig. 11 (-41.96 %), Fig. 8 (0.097 N) [bounds 0.08, 0.4] upper arm with its drum sector: a 0.22 m aluminium tube and sector (80 g) up to a machined arm (400 g)
m_2:    0.1876   # kg [fit] Fig. 5 (f_n 3.20 N, -79.98 %), Fig. 10 (-45.43 %), Fig. 11 (-41.96 %), Fig. 8 (0.097 N) [bounds 0.03, 0.2] crank with its drum sector: a 5 cm lever (30 g) up to one with a large sector (200 g)
m_3:    0.0798   # kg [fit] Fig. 5 (f_n 3.20 N, -79.98 %), Fig. 10 (-45.43 %), Fig. 11 (-41.96 %), Fig. 8 (0.097 N) [bounds 0.06, 0.3] forearm parallelogram, two 0.26 m rods and two end pieces: thin rods (60 g) up to tubes (300 g)
m_4:    0.0286   # kg [fit] Fig. 5 (f_n 3.20 N, -79.98 %), Fig. 10 (-45.43 %), Fig. 11 (-41.96 %), Fig. 8 (0.097 N) [bounds 0.02, 0.15] elbow piece with the gamma bearings: two miniature bearings in a block (20 g) up to 150 g
m_5:    0.0492   # kg [fit] Fig. 5 (f_n 3.20 N, -79.98 %), Fig. 10 (-45.43 %), Fig. 11 (-41.96 %), Fig. 8 (0.097 N) [bounds 0.02, 0.12] coupler, one 0.22 m rod: 20 g up to 120 g
m_e:    0.1419   # kg [fit] Fig. 5 (f_n 3.20 N, -79.98 %), Fig. 10 (-45.43 %), Fig. 11 (-41.96 %), Fig. 8 (0.097 N) [bounds 0.1, 0.5] platform with handle and force sensor: 100 g up to 500 g
m_aux:  0.0204   # kg [fit] Fig. 5 (f_n 3.20 N, -79.98 %), Fig. 10 (-45.43 %), Fig. 11 (-41.96 %), Fig. 8 (0.097 N) [bounds 0.02, 0.15] auxiliary constraint component: 20 g up to 150 g
l_C3P1: 0.0366   # m [fit] Fig. 5 (f_n 3.20 N, -79.98 %), Fig. 10 (-45.43 %), Fig. 11 (-41.96 %), Fig. 8 (0.097 N) [bounds 0.02, 0.2] upper arm's centre of mass within the 0.22 m arm, the sector near the motor
l_C3P2: 0.0482   # m [fit] Fig. 5 (f_n 3.20 N, -79.98 %), Fig. 10 (-45.43 %), Fig. 11 (-41.96 %), Fig. 8 (0.097 N) [bounds 0.005, 0.05] crank's centre of mass within its 0.05 m
l_C2P3: 0.1443   # m [fit] Fig. 5 (f_n 3.20 N, -79.98 %), Fig. 10 (-45.43 %), Fig. 11 (-41.96 %), Fig. 8 (0.097 N) [bounds 0.065, 0.195] forearm's centre of mass in the middle half of its 0.26 m
l_C2P4: 0.0287   # m [fit] Fig. 5 (f_n 3.20 N, -79.98 %), Fig. 10 (-45.43 %), Fig. 11 (-41.96 %), Fig. 8 (0.097 N) [bounds 0.0, 0.03] elbow piece, a compact block at C_i2 (within 3 cm)
l_C4P5: 0.1231   # m [fit] Fig. 5 (f_n 3.20 N, -79.98 %), Fig. 10 (-45.43 %), Fig. 11 (-41.96 %), Fig. 8 (0.097 N) [bounds 0.055, 0.165] coupler's centre of mass in the middle half of its 0.22 m
