# Lame: elastic thick-walled cylinder under 1 MPa confinement, no fluid (report 3.5 geometry
# and rock). The static FE path (-mech fe, P1, SNES with MUMPS): the fast route to an equilibrium
# state; -mech fdem solves the same case explicitly (see cases/poro-cylinder/b.yaml).
mesh_geometry: quarter_disc
mesh_R_w: 0.5            # m
mesh_R_o: 3.0            # m
mesh_h_well: 0.025       # m, graded to
mesh_h_outer: 0.075      # m
mech: fe
mech_fe_degree: 1
mech_E: 4.7e9            # Pa
mech_nu: 0.26
couple_flow: thiem
darcy_P_o: 0             # dry
darcy_P_w: 0
load_convention: total   # dry: both conventions agree
load_confinement: 1.0e6  # Pa
load_rollers: bottom:y,left:x
output_profile: profile.csv
output_profile_angle: 45
