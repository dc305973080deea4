# The report's field-scale well (section 6.1): a borehole of diameter D = 0.2 m in a square of
# edge 40 D, sandstone (density 2000, E 19.5 GPa, nu 0.265, f_t 3.5 MPa, G_I 30 J/m^2, c 17.9 MPa,
# phi 22 deg, G_II 190 J/m^2; UCS 53.15 MPa), in-situ sigma_x 12.76 MPa and sigma_y 25.51 MPa
# (compressive), dry. Kirsch's wall hoop stress 3 sigma_y - sigma_x = 63.77 MPa at the sigma_min
# azimuth (the x axis, 0 and 180 deg) exceeds the UCS: the wall breaks out there.
#   build/breakout -options_file cases/field-well/field-well.yaml
# The run starts at the in-situ stresses and then raises both far-field stresses together (the
# load factor of -load_schedule), because at the in-situ stresses this FDEM wall holds: the damage
# stays below 1.2 % (docs/fracture.md). It prints the first broken joint's load factor and the
# breakout's azimuth (mod 180 deg, from +x: the sigma_min direction is 0) and depth
# (summary.json: mechanics.fracture.first_break_load_factor, breakout_*);
# python3 scripts/plot_fracture.py output/field-well --zoom 0.3 draws the pattern. The elastic
# stage against Kirsch: -fdem_joint_law elastic -load_schedule 0,1,1,1 -fdem_max_time 3e-4 (wall_hoop_effective_stress_Pa
# and mechanics.errors in summary.json).
# Rules (docs/fracture.md):
#   mesh D x 0.025 = 5 mm at the hole, held over the fracture zone, graded to D x 10 at the edge;
#   fracture zone radius 2 R (where Kirsch's hoop stress on the x axis has fallen to 31.5 MPa, 1.23
#     times the far field's largest, below the UCS even at load factor 1.6; beyond it the rock is
#     a bonded continuum);
#   joint penalties p_n = 50 E, p_t = 10 p_n (the report's TWC ratios: 2.35e11 = 50 x 4.7 GPa);
#   the run starts from the static FE equilibrium of the in-situ stresses around the open hole
#     (an 8 m square needs hundreds of wave transits to load from rest); local damping 0.8 on the
#     bonded elements, loose fragments undamped; removal circle D - 2h;
#   the far field rises 10 % per 10 P-wave transits of the fracture zone (0.4 m / 3.47 km/s =
#     0.115 ms each), from the in-situ stresses (factor 1) to factor 1.6 at 6.9 ms, the end.
mesh_geometry: square
mesh_R_w: 0.1             # m
mesh_L: 8.0               # m (40 D)
mesh_h_well: 0.005        # m (D x 0.025)
mesh_h_radius: 0.21       # m
mesh_h_outer: 2.0         # m (D x 10: D x 20 with this linear grading leaves slivers of 0.8 deg)
mech: fdem
mech_rho: 2000            # kg/m^3
mech_E: 19.5e9            # Pa
mech_nu: 0.265
couple_flow: thiem
darcy_P_o: 0              # dry
darcy_P_w: 0
fdem_joint_law: munjiza-mixed
fdem_ft: 3.5e6            # Pa
fdem_GI: 30               # J/m^2
fdem_cohesion: 17.9e6     # Pa
fdem_joint_friction: 0.404  # tan 22 deg
fdem_GII: 190             # J/m^2
fdem_pn: 9.75e11          # Pa (50 E)
fdem_pt: 9.75e12          # Pa
fdem_fracture_radius: 0.2       # m
fdem_removal_diameter: 0.19     # m
fdem_initial_state: static_fe
fdem_damping: local
fdem_damping_scope: bonded
fdem_stop: false
fdem_max_time: 6.9e-3           # s
load_convention: total
load_outer: far_field
load_sx: -12.76e6         # Pa
load_sy: -25.51e6         # Pa
load_schedule: 0,1,6.9e-3,1.6   # t [s], load factor pairs
output_series_every: 20000
output_profile: profile.csv
output_profile_angle: 0
