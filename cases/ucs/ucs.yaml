# Uniaxial compression (UCS) of the Table 3.2.3.1 rock (report section 6 asks for the calibration
# tests): a 50 x 100 mm specimen, every element in the fracture zone, frictionless platens: the
# bottom held in y, the top driven down, one point fixed against rigid motion. The emergent peak
# platen stress (summary.json: peak_platen_stress_Pa_top) is compared with Mohr-Coulomb,
# UCS = 2 c cos(phi) / (1 - sin(phi)) = 10.25 MPa for c 3.5 MPa, tan(phi) 0.39.
#   build/breakout -options_file cases/ucs/ucs.yaml
# Rules: platen speed 0.05 m/s, so the peak strain (about UCS/E = 2.2e-3) is reached after about
# 65 P-wave transits of the specimen (quasi-static: the monitor's E_k/E_s stays small); run to
# twice that strain. Mesh H/40 (-mesh_h 0).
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
fdem_max_time: 8.8e-3          # s: 0.44 mm of platen travel, twice the peak strain
load_convention: effective
load_confinement: 0
load_velocity: top:y:-0.05,bottom:y:0
load_fix_points: 0,-0.05
output_series_every: 20000
