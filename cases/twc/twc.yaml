# The thick-walled-cylinder (TWC) solids-production test of the report (section 5.2; laboratory
# procedure 4.5.1, data in cases/twc/lab.csv and docs/twc-lab.md): a hole of 19 mm in a disc of
# 95 mm, 1.5 mm mesh, Table 3.2.3.1 rock and joints, the boundary pore pressure 0.12 MPa with the
# Thiem field to 0 at the hole, confinement raised in stages: ramp until production starts, hold
# until no element has been removed for the hold time, +10 %, ... up to 11.5 MPa or collapse.
#   build/breakout -options_file cases/twc/twc.yaml
#   python3 scripts/plot_solids.py output/twc
# Numerical parameters and their rules (docs/fracture.md):
#   the fracture zone grows with the failure (docs/prediction.md, section 3): it starts empty, and a
#     bonded element becomes jointed when its stress reaches 0.3 of the joints' Mohr-Coulomb
#     envelope, or when damage reaches the zone's last layer next to it; its joints start from the
#     rock's current state (no force jump). A fixed zone (the 25 mm of earlier versions:
#     -fdem_zone_growth 0 -fdem_fracture_radius 25e-3) damages first at its own edge, at 3.7 MPa;
#   produced = transported (docs/prediction.md, section 6): a fragment cut loose from the rock is
#     removed and counted once half of its area is in the hole, where the seepage force and its own
#     dynamics carried it (the lab's flush then takes it out); no element size enters. The report's
#     removal circle (an element whose centroid enters d_r; the report does not state d_r) is the
#     other definition: -fdem_produced circle -fdem_removal_diameter 16e-3 (1.5 mm inside the hole),
#     which counted almost nothing on fine meshes;
#   ramp rate: 10 % of the last level per 10 P-wave transits, paused while E_k/E_s > 1e-3 and while
#     a fragment cut loose is on its way to the hole (up to one hold time): it travels at the
#     confinement that cut it loose, as in the laboratory, whose ramp is slow against the travel
#     (docs/prediction.md section 9: without the pause the onset carried the 0.6 ms of travel times
#     the ramp rate, -7 % per halving of the rate; with it -2.3 %);
#   hold: 20 P-wave transits without removal; dt = 0.8 dt_crit (elements, joints, contact);
#   local damping (Cundall, 0.8) on the bonded elements only: an element with a broken joint moves
#     undamped, so the fragments fall into the hole by their own dynamics (docs/fracture.md);
#   mesh 1.5 mm out to 27 mm (2.8 hole radii), graded to 6 mm at the outer boundary.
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
couple_flow: thiem        # the report's analytic pore pressure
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
fdem_fracture_radius: 0         # m: the zone starts empty ...
fdem_zone_growth: 0.3           # ... and grows (eta, a fraction of the failure envelope)
fdem_produced: transport        # (circle: with fdem_removal_diameter 16e-3)
fdem_damping: local
fdem_damping_scope: bonded
load_convention: effective      # the report's
load_confinement: 1.0e6         # Pa: the unit the staged factor scales
load_staged: true
load_stage_max: 11.5e6          # Pa
load_stage_increase: 0.1
load_stage_transport_pause: true
load_well_pressure: 0
output_series_every: 20000
