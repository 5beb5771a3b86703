# Delta-like haptic device: default parameters (SI units, angles in rad), by the symbols of "Improving
# the Force Display of Haptic Device Based on Gravity Compensation for Surgical Robotics", Section 2,
# eqs. (1)-(11), Fig. 2. The geometry these symbols describe is in parameters.py's docstring. Edit any
# subset and load it with load_delta_parameters(path); keys not given keep these defaults.
#
# Sources: [paper] a number printed in the paper; [chosen] the paper gives no number, the value is a
# physically plausible choice explained in its comment; [fit] chosen so that a figure the paper reports
# comes out (the figure is named). The paper prints no dimensions or masses, so nothing here is [paper].

g: 9.81                         # m/s^2 [chosen] standard gravity

# Mounting of the two chains [chain 1, chain 2]: mirror images in the x-z plane, both reaching forward
# (+x) and turned inwards by 20 deg, so that their lateral (gamma) singular lines do not coincide.
x_i3: [0.0, 0.0]                # m [chosen] motor axes in one vertical plane x = 0
y_i3: [-0.12, 0.12]             # m [chosen] 24 cm between the two chains' motor blocks
z_i3: [0.0, 0.0]                # m [chosen] motor axes at the height of the origin
theta_i: [-1.2217304763960306, -1.9198621771937625]  # rad [chosen] -90 deg + 20 deg and -90 deg - 20 deg

# Lengths (both chains)
l: 0.04                         # m [chosen] l_{C_i1 P_e}, platform half-width along y (8 cm handle block)
l_C2C3: 0.22                    # m [fit] upper arm; with l_C1C2 and the limits gives the 3023 vertices of Section 4.2 at 20 mm
l_C1C2: 0.26                    # m [fit] forearm; see l_C2C3
l_C3C4: 0.05                    # m [chosen] crank, short side of the first parallelogram

# Centre-of-mass distances, eqs. (8)-(9)
l_C3P1: 0.10                    # m [chosen] upper arm with its cable drum sector near the motor
l_C3P2: 0.02                    # m [chosen] crank, mostly its cable drum sector
l_C2P3: 0.13                    # m [chosen] forearm parallelogram, uniform rods: half of l_C1C2
l_C2P4: 0.01                    # m [chosen] elbow piece, compact block at C_i2
l_C4P5: 0.11                    # m [chosen] coupler, uniform rod: half of l_C2C3

# Masses (both chains), eq. (7), and the platform, eq. (10)
m_1: 0.20                       # kg [fit] upper arm with drum sector; the masses give > 8 N along z uncompensated (Section 5)
m_2: 0.10                       # kg [chosen] crank with drum sector
m_3: 0.15                       # kg [chosen] forearm parallelogram (two rods and two end pieces)
m_4: 0.08                       # kg [chosen] elbow piece with the gamma bearings
m_5: 0.06                       # kg [chosen] coupler rod
m_e: 0.30                       # kg [chosen] moving platform with handle and force sensor (Section 5)
m_aux: 0.08                     # kg [chosen] auxiliary constraint component, moving with the platform

# Motors and cable drives [chosen]: the paper names no motor. The 150 W, 60.3 mN*m/A class of the
# five-link device with a 10:1 cable reduction gives 3 N*m at 5 A per joint, twice the 1.58 N*m the
# uncompensated device needs somewhere in its workspace.
K: 0.0603                       # N*m/A [chosen]
G_alpha: 10.0                   # 1 [chosen]
G_beta: 10.0                    # 1 [chosen]
rotor_inertia: 1.42e-5          # kg*m^2 [chosen] as the five-link device's motors

# Passive compensation mechanism (Section 3), used when it is switched on (inspect --passive on)
counterweight_mass: 0.32        # kg [paper] the prototype's counterweights, in total (Section 5)
leverage: 2.0                   # 1 [paper] P_nP_0 / P_mP_0 (Section 3.1): f_n = counterweight_mass g / leverage

# Joint limits [lower, upper], rad (both chains) [fit] to the 3023 vertices at 20 mm of Section 4.2
# (3046 vertices with the grid through the origin and singularity margin 0.05; the volume is 0.0244 m^3).
alpha_limits: [-0.4, 1.0]       # upper arm elevation, -23 to 57 deg
beta_limits: [1.3, 2.9]         # crank elevation, 74 to 166 deg (the forearm points the opposite way)
gamma_limits: [-0.75, 0.75]     # lateral forearm angle, +-43 deg
beta_minus_alpha_limits: [0.6, 2.45]  # first parallelogram kept 34 deg from folding on either side
