# Poroelastic thick-walled cylinder, report 3.5, case (c) confinement 1 MPa and P_o = 1 MPa, P_w = 0.
# Explicit FDEM to equilibrium (dynamic relaxation with the stop rule) against the closed-form
# solution of docs/analytic.md; errors of u and of the hoop stress go to summary.json.
# The report's disc (well 1 m, disc 6 m) is modelled as a quarter with symmetry rollers: the same
# solution for a quarter of the cost.
mesh_geometry: quarter_disc
mesh_R_w: 0.5            # m
mesh_R_o: 3.0            # m
mesh_h_well: 0.075       # m, the report's FDEM mesh size
mesh_h_outer: 0.075      # m
mech: fdem
mech_rho: 2580           # kg/m^3
mech_E: 4.7e9            # Pa
mech_nu: 0.26
mech_alpha: 1.0
fdem_pn: 2.35e11         # Pa, joint penalties of the report (used where joints exist)
fdem_pt: 2.35e12         # Pa
# Elastic scene: no rock breaks, so no joints (continuum zone everywhere). -fdem_fracture_radius -1
# gives the report's fully jointed mesh: its joints add a compliance of about h/p_n (docs/fdem.md).
fdem_fracture_radius: 0
fdem_damping: local      # quasi-static: Cundall's local damping, 0.8
couple_flow: thiem       # the report's analytic pore pressure
darcy_P_w: 0             # Pa
darcy_P_o: 1.0e6
load_convention: effective   # the report's: boundary loads act on the elements' (effective) stress
load_confinement: 1.0e6
load_well_pressure: 0
load_rollers: bottom:y,left:x
output_profile: profile.csv
output_profile_angle: 45
