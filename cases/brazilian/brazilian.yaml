# Brazilian (indirect tensile) test of the Table 3.2.3.1 rock (report section 6 calls for it): a
# disc loaded across a diameter by two platens acting on arcs of +-5 degrees (the curved jaws of
# ISRM's method), the bottom held, the top driven down, every element in the fracture zone.
# Tensile strength from the peak load P per unit thickness through the held platen:
# sigma_t = 2 P / (pi D) (summary.json: peak_platen_force_N_per_m_bottom), against f_t = 0.81 MPa.
#   build/breakout -options_file cases/brazilian/brazilian.yaml
# Rules (docs/fracture.md, Brazilian):
#  - Disc size: D >= 2.5 l_ch, l_ch = E G_I / f_t^2 = 72 mm the rock's cohesive length, so the
#    nominal strength measures f_t and not the process zone (the cohesive size effect: on a 50 mm
#    disc, D = 0.7 l_ch, 2P/(pi D) reads 1.28 f_t). D = 0.2 m = 2.8 l_ch. The laboratory's 38 mm
#    discs (report Table 2.2.1) are inside the size effect: run them with -mesh_R_o 0.019.
#  - Mesh: element edges along the loaded diameter (-mesh_embed_diameter). The report counts a
#    Brazilian test only when it splits along that diameter (4.4: other failure modes were
#    excluded from its data); an unstructured mesh has no edges there (its zigzag at 30 degrees
#    sees no normal stress) and reads +74 % at this size. Size D/40 (-mesh_h 0): each loading arc
#    spans 3.5 elements.
#  - Platen speed 0.02 m/s: the failure (diametral closure about 3 P/E) comes after about 60
#    P-wave transits of the disc; run to about 1.4 times the peak's time.
mesh_geometry: solid_disc
mesh_R_o: 0.1
mesh_platen_angle: 5
mesh_embed_diameter: true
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
fdem_max_time: 16e-3
load_convention: effective
load_confinement: 0
load_velocity: top:y:-0.02,bottom:y:0
load_fix_points: 0,-0.1
output_series_every: 20000
