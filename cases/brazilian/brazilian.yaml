# Brazilian (indirect tensile) test of the Table 3.2.3.1 rock (report section 6 calls for it): a
# disc of diameter D = 50 mm, every element in the fracture zone, loaded across a diameter by two
# platens acting on arcs of +-5 degrees (the curved jaws of ISRM's method), the bottom held, the
# top driven down. Tensile strength from the peak load P per unit thickness: sigma_t = 2 P / (pi D)
# (summary.json: peak_platen_force_N_per_m_top), against f_t = 0.81 MPa.
#   build/breakout -options_file cases/brazilian/brazilian.yaml
# Rules: platen speed 0.02 m/s, so the expected failure (diametral closure about 3 P/E) comes after
# about 60 P-wave transits of the disc; run to twice that. Mesh D/40 (-mesh_h 0).
mesh_geometry: solid_disc
mesh_R_o: 0.025
mesh_platen_angle: 5
darcy_P_o: 0
darcy_P_w: 0
mech: fdem
mech_rho: 2580
mech_E: 4.7e9
mech_nu: 0.26
fdem_joint_law: munjiza-mixed
fdem_ft: 0.81e6
fdem_GI: 10
fdem_cohesion: 3.5e6
fdem_joint_friction: 0.39
fdem_GII: 30
fdem_pn: 2.35e11
fdem_pt: 2.35e12
fdem_fracture_radius: -1
fdem_damping: local
fdem_stop: false
fdem_max_time: 4e-3
load_convention: effective
load_confinement: 0
load_velocity: top:y:-0.02,bottom:y:0
load_fix_points: 0,-0.025
output_series_every: 20000
