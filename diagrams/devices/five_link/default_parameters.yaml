# Five-link haptic device: default parameters (SI units), by the symbols of "Design of a new five-link
# haptic device considering its dynamics", Section 2.2. Copy this file (`hapticsim params five-link`),
# edit any subset of the values, and pass it with --params; keys not given keep these defaults.
#
# Sources: [paper] a number printed in the paper; [chosen] the paper gives no number, the value is a
# physically plausible choice explained in its comment; [fit] chosen so that a figure the paper reports
# comes out (the figure is named).

g: 9.81                 # m/s^2 [chosen] standard gravity

# Lengths
L1: 0.35                # m [fit] links B and C; with L3 and the joint limits gives the 60 x 30 x 80 cm workspace of Fig. 5
L2: 0.10                # m [chosen] link D, the short side of the parallelogram (and its span on link A)
L3: 0.31                # m [fit] link A, joint with C to the handle point; see L1
d: 0.035                # m [chosen] half-width of the yaw carriage E: links B, D sit at +d, link C at -d

# Centre-of-mass positions along each link (signed; negative = behind the proximal joint)
L_ac: 0.224             # m [chosen] tube 0.15 kg centred at 0.155 m plus the 0.12 kg gripper at the tip (0.31 m)
L_bc: 0.175             # m [chosen] uniform tube, centre at L1 / 2
L_cc: -0.0125           # m [chosen] tube 0.18 kg centred at 0.175 m plus the 0.50 kg counterbalance at -0.08 m
L_dc: -0.0606           # m [chosen] tube 0.07 kg centred at 0.05 m plus the 0.40 kg counterbalance at -0.08 m
L_ec: 0.02              # m [chosen] carriage centre of mass slightly forward of the yaw axis (pulleys, cable anchors)

# Masses
M_G: 0.12               # kg [chosen] gripper (handle with its bearing)
M_Ar: 0.15              # kg [chosen] link A, aluminium tube 0.31 m
M_B: 0.12               # kg [chosen] link B, aluminium tube 0.35 m
M_BC: 0.50              # kg [chosen] counterbalance of link C (partly balances links A and B about the theta3 axis)
M_Cr: 0.18              # kg [chosen] link C, carries the cable drum segment of axis 3
M_BD: 0.40              # kg [chosen] counterbalance of link D
M_Dr: 0.07              # kg [chosen] link D
M_E: 0.90               # kg [chosen] yaw carriage with pulleys

# Principal moments of inertia about each centre of mass (kg*m^2), link frames as in parameters.py:
# x = pitch axis, y along the link, z in the arm plane. Estimated as 12 mm-radius tubes plus lumped
# masses (solid spheres of 25-30 mm radius) shifted to the combined centre of mass [chosen].
I_xxA: 2.84e-3
I_yyA: 5.2e-5
I_zzA: 2.84e-3
I_xxB: 1.23e-3
I_yyB: 1.7e-5
I_zzB: 1.23e-3
I_xxC: 1.064e-2
I_yyC: 2.06e-4
I_zzC: 1.064e-2
I_xxD: 1.21e-3
I_yyD: 1.54e-4
I_zzD: 1.21e-3
I_xxE: 1.5e-3           # carriage as a 0.9 kg, 10 cm box
I_yyE: 1.5e-3
I_zzE: 1.5e-3

# Transmission and motors, per motor [theta1, theta2, theta3]
G: [10.0, 10.7, 10.7]   # 1 [paper] cable reduction, eq. (8)
K: [0.0603, 0.0603, 0.0603]          # N*m/A [paper] torque constant, eq. (8)
rotor_inertia: [1.42e-5, 1.42e-5, 1.42e-5]  # kg*m^2 [chosen] rotor of a 150 W, 60.3 mN*m/A brushed DC motor (maxon RE 40 class); reflected to the joint as G^2 * rotor_inertia

# Joint limits [lower, upper], rad [fit] to the 60 x 30 x 80 cm workspace of Fig. 5
theta1_limits: [-0.48, 0.48]
theta2_limits: [-0.75, 1.31]
theta3_limits: [-0.87, 1.03]
theta2_minus_theta3_limits: [0.65, 2.49]
