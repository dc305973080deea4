# Triaxial (plane-strain biaxial) compression of the Table 3.2.3.1 rock (report section 6 asks
# for the calibration tests): the UCS specimen (50 x 100 mm, every element in the fracture zone,
# frictionless platens, the bottom held in y, the top driven down) with a confining pressure
# sigma_3 on its sides. The emergent peak axial stress through the held platen
# (summary.json: peak_platen_stress_Pa_bottom) is compared with Mohr-Coulomb,
#   sigma_1 = UCS + sigma_3 (1 + sin phi)/(1 - sin phi) = 10.25 + 2.14 x 2 = 14.53 MPa
# for c 3.5 MPa, tan(phi) 0.39, sigma_3 2 MPa (-load_confinement; it acts on 'outer', all four
# sides, and on the platens' driven components it is taken by the constraint).
#   build/breakout -options_file cases/triaxial/triaxial.yaml
# Rules: the confinement ramps over 10 P-wave transits of the specimen (0.67 ms, -load_ramp_time)
# while the platen starts at 0.05 m/s (the UCS rate: by then the axial strain is 3e-4, a tenth of
# the peak strain); the peak strain, about sigma_1/E = 3.1e-3, comes after about 90 transits; run
# to twice that strain. Mesh H/40 (-mesh_h 0).
mesh_geometry: rectangle
mesh_width: 0.05
mesh_height: 0.1
darcy_P_o: 0              # dry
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
fdem_fracture_radius: -1       # every element can fracture
fdem_damping: local
fdem_stop: false
fdem_max_time: 12.4e-3         # s: 0.62 mm of platen travel, twice the peak strain
load_convention: effective
load_confinement: 2.0e6        # Pa, sigma_3
load_ramp_time: 0.67e-3        # s
load_velocity: top:y:-0.05,bottom:y:0
load_fix_points: 0,-0.05
output_series_every: 20000
