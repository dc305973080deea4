# Tutorial (docs/tutorial-user-mesh.md), step 3: explicit FDEM to equilibrium on the user's mesh
# cases/user-mesh/tunnel.geo: the same labels, rock, pore pressure (couple_flow darcy_once, one
# Darcy solve on this mesh), loads, rollers and convention as fe.yaml (read its header), so that
# the explicit and the static mechanics can be compared on one mesh.
#   ./build/breakout -options_file cases/user-mesh/fdem.yaml      (from the source folder)
# Method: central differences from rest with the loads applied at once, Cundall's local damping
# (0.8) as dynamic relaxation, stopped by the stop rule (kinetic/strain energy < 1e-10 and
# out-of-balance force < 1e-6 of the external force); bounded by fdem_max_steps (about 12,000
# steps are needed at this mesh, under a second), so a case that does not settle ends instead of
# running on: summary.json says "equilibrium": true or false.
# Elastic: no joints (fdem_fracture_radius 0: the whole block a bonded continuum). The rollers are
# required here: under compressive dead loads an unsupported block's rigid rotation is unstable,
# and the explicit run turns it over (see the tutorial).
# Result: equilibrium after 12150 steps (0.5 s), wall hoop stress -60.07 MPa (static FE -59.98).
# Output: output/user-mesh-fdem/ (summary.json, fields.xmf/.h5 the final state, series.xmf/.h5
# the time series on the FDEM mesh, series.csv the energies, options.yaml).
output_case: user-mesh-fdem
mesh_file: cases/user-mesh/tunnel.geo
mesh_label_well: tunnel_wall
mesh_label_outer: far_boundary
mesh_label_rock: sandstone
darcy_P_w: 0              # Pa
darcy_P_o: 1.0e6          # Pa
darcy_mu: 1.0e-3          # Pa s
darcy_k: 1.0e-13          # m^2
mech: fdem
mech_rho: 2000            # kg/m^3
mech_E: 19.5e9            # Pa
mech_nu: 0.265
mech_alpha: 1.0
couple_flow: darcy_once   # the default on a non-annular mesh
fdem_joint_law: elastic
fdem_fracture_radius: 0   # no joints: elastic continuum
fdem_damping: local
fdem_max_steps: 100000    # bound: about 8 times what this mesh needs
output_series_every: 1000
load_convention: total
load_outer: far_field
load_sx: -10.0e6          # Pa
load_sy: -15.0e6          # Pa
load_well_pressure: 0     # Pa
load_rollers: floor:y,west_side:x
output_profile_angle: 20  # deg
options_left:
