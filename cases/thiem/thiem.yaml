# Thiem verification: steady radial flow to a well in a homogeneous annulus.
# Geometry of report 3.5 (well diameter 1 m, disc diameter 6 m); P_o = 1 MPa, P_w = 0.
mesh_geometry: disc
mesh_R_w: 0.5          # m
mesh_R_o: 3.0          # m
mesh_h_well: 0.025     # m, graded linearly to
mesh_h_outer: 0.075    # m (the report's 75 mm FDEM mesh size)
darcy_degree: 1
darcy_P_w: 0           # Pa
darcy_P_o: 1.0e6       # Pa
darcy_mu: 1.0e-3       # Pa s (water)
darcy_k: 1.0e-13       # m^2 (about 100 mD)
output_profile: profile.csv
output_profile_angle: 0
options_left:
