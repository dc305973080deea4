# Heterogeneous permeability: the Thiem annulus (report 3.5 geometry) with a seeded log-normal
# field (geometric mean 1e-13 m^2, sigma_lnk 1.5, correlation length 0.4 m) and a damaged,
# ten times more permeable ring around the well (inclusion of radius 1 m, k 1e-12 m^2 overlaid
# on the field). Compare profile.png with the homogeneous Thiem curve and fields.xmf in ParaView.
mesh_geometry: disc
mesh_R_w: 0.5
mesh_R_o: 3.0
mesh_h_well: 0.025
mesh_h_outer: 0.075
darcy_P_w: 0
darcy_P_o: 1.0e6
darcy_mu: 1.0e-3
darcy_k_field: lognormal
darcy_k: 1.0e-13
darcy_k_lognormal_sigma: 1.5
darcy_k_lognormal_length: 0.4
darcy_k_lognormal_seed: 2024
darcy_k_inclusion_x: 0
darcy_k_inclusion_y: 0
darcy_k_inclusion_r: 1.0
darcy_k_inclusion_k: 1.0e-12
output_profile: profile.csv
output_profile_angle: 45
options_left:
