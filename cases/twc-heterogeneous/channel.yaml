# The TWC scene of cases/twc (read its header for the rules) on a rock with a high-permeability
# channel: a band 4 mm wide, 100 times the rock's 1e-13 m^2, parallel to x and cutting the upper
# wall (5 mm < y < 9 mm, the hole radius 9.5 mm), the same rock otherwise, with the two-way flow
# coupling. What it shows: the pressure drawn down along the channel into the hole, and the
# breakout against the homogeneous two-way run (build/breakout -options_file cases/twc/twc.yaml
# -couple_flow darcy); docs/coupling.md.
#   build/breakout -options_file cases/twc-heterogeneous/channel.yaml
mesh_geometry: disc
mesh_R_w: 9.5e-3          # m
mesh_R_o: 47.5e-3         # m
mesh_h_well: 1.5e-3       # m
mesh_h_outer: 6e-3        # m
mesh_h_radius: 27e-3      # m
mech: fdem
mech_rho: 2580            # kg/m^3 (Table 3.2.3.1)
mech_E: 4.7e9             # Pa
mech_nu: 0.26
mech_alpha: 1.0
couple_flow: darcy        # two-way: the Darcy solve follows the cavity and the cracks (docs/coupling.md)
darcy_P_w: 0              # Pa
darcy_P_o: 0.12e6         # Pa, boundary pore pressure (Table 3.3.1)
fdem_joint_law: munjiza-mixed
fdem_ft: 0.81e6           # Pa
fdem_GI: 10               # J/m^2
fdem_cohesion: 3.5e6      # Pa
fdem_joint_friction: 0.39
fdem_GII: 30              # J/m^2
fdem_pn: 2.35e11          # Pa
fdem_pt: 2.35e12          # Pa
fdem_fracture_radius: 25e-3     # m
fdem_removal_diameter: 16e-3    # m
fdem_damping: local
fdem_damping_scope: bonded
load_convention: effective      # the report's
load_confinement: 1.0e6         # Pa: the unit the staged factor scales
load_staged: true
load_stage_max: 11.5e6          # Pa
load_stage_increase: 0.1
load_well_pressure: 0
output_series_every: 20000
darcy_k_field: layers
darcy_k_layer_angle: 0          # layers parallel to x
darcy_k_layer_bounds: 5e-3,9e-3 # m, along y
darcy_k_layer_values: 1e-13,1e-11,1e-13  # m^2
