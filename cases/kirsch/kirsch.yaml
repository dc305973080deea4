# Kirsch: the report's field well (6.1) before failure. A hole of diameter D = 0.2 m in a square
# of edge 40 D under sigma_x = -12.76 MPa and sigma_y = -25.51 MPa (tension-positive), dry,
# elastic. Explicit FDEM to equilibrium. sigma_tt at the wall on the x axis against Kirsch's
# 3 sigma_max - sigma_min = 63.77 MPa (compressive) is printed and written to summary.json.
# A quarter with symmetry rollers: the same solution for a quarter of the cost.
mesh_geometry: quarter_square
mesh_R_w: 0.1            # m (D = 0.2 m)
mesh_L: 8.0              # m (40 D)
mesh_h_well: 0.005       # m (D x 0.025)
mesh_h_outer: 1.0        # m (the report's D x 20 = 4 m at the edge leaves too few elements on a quarter)
mech: fdem
mech_rho: 2000           # kg/m^3
mech_E: 19.5e9           # Pa
mech_nu: 0.265
fdem_fracture_radius: 0  # elastic: no joints
fdem_damping: local
# Graded mesh: the 5 mm elements at the hole set dt; masses raised where a step of 1e-5 s would
# be unstable (8 % more mass, equilibrium in 19x fewer steps; docs/fdem.md).
fdem_mass_scaling: 1.0e-5
couple_flow: thiem
darcy_P_o: 0             # dry
darcy_P_w: 0
load_convention: total
load_outer: far_field
load_sx: -12.76e6        # Pa
load_sy: -25.51e6        # Pa
load_rollers: bottom:y,left:x
output_profile: profile.csv
output_profile_angle: 0
