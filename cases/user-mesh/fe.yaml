# Tutorial (docs/tutorial-user-mesh.md), step 2: static FE elasticity (-mech fe, P1, SNES with
# MUMPS) on the user's mesh cases/user-mesh/tunnel.geo (a 0.6 m x 0.4 m sandstone block, an
# elliptical tunnel off the block's centre, tilted 20 degrees, centred at the origin), with the
# pore pressure of the Darcy solve of step 1 (darcy.yaml) on the same mesh.
#   ./build/breakout -options_file cases/user-mesh/fe.yaml        (from the source folder)
# Labels: the user's physical names mapped onto breakout's roles, as in darcy.yaml; the rollers
# name the user's curves "floor" and "west_side" directly (-load_rollers takes any physical name).
# Loads: the in-situ stresses sigma_x = -10 MPa, sigma_y = -15 MPa (tension positive) as the
# traction sigma.n on the block's sides (load_outer far_field, on 'outer' = "far_boundary"); the
# floor held in y and the west side in x (smooth rigid walls: they take the normal traction there),
# which also removes the rigid-body motion; the tunnel open (no support pressure) and drained
# (p = 0 on its wall), p = 1 MPa on the sides.
# Convention: total (Biot): the far-field traction is the total stress; the rock's skeleton carries
# the effective stress sigma' = sigma + alpha p I (tension positive). Stated, so that the case says
# which stress its boundary loads act on.
# Pore pressure: couple_flow darcy_once, one Darcy solve on this mesh. It is breakout's default on
# a mesh that is not a concentric annulus; the analytic Thiem field is p(r) about the origin
# between two circles and does not describe flow to an ellipse in a rectangle.
# output_profile_angle 20: the wall hoop stress is measured where the ray at 20 degrees meets the
# wall, the end of the ellipse's major axis (the stress concentration under the larger sigma_y).
# Result (2508 cells): effective hoop stress -59.98 MPa at the wall on the 20 degree ray; the
# largest displacement 0.321 mm, at the top side. Checked against Inglis' elliptical hole in the
# tutorial (-mesh_file cases/user-mesh/tunnel-inglis.geo -darcy_P_o 0).
# Output: output/user-mesh-fe/ (summary.json, fields.xmf/.h5 with p, the displacement and the
# stresses, options.yaml).
output_case: user-mesh-fe
mesh_file: cases/user-mesh/tunnel.geo
mesh_label_well: tunnel_wall      # the opening: P_w, the tunnel pressure
mesh_label_outer: far_boundary    # the block's sides: P_o, the far-field traction
mesh_label_rock: sandstone
darcy_P_w: 0              # Pa, drained tunnel
darcy_P_o: 1.0e6          # Pa
darcy_mu: 1.0e-3          # Pa s
darcy_k: 1.0e-13          # m^2
mech: fe
mech_fe_degree: 1
mech_E: 19.5e9            # Pa (the report's 6.1 sandstone)
mech_nu: 0.265
mech_alpha: 1.0           # Biot coefficient
couple_flow: darcy_once   # the Darcy pore pressure on this mesh (the default on a non-annular mesh)
load_convention: total    # the far-field traction is the total stress
load_outer: far_field     # sigma.n of the in-situ stresses on 'outer'
load_sx: -10.0e6          # Pa, tension positive
load_sy: -15.0e6          # Pa
load_well_pressure: 0     # Pa, open tunnel
load_rollers: floor:y,west_side:x
output_profile_angle: 20  # deg: the wall point of the reported hoop stress
options_left:
