# Tutorial (docs/tutorial-user-mesh.md), step 1: Darcy flow on a user's own mesh. The gmsh file
# cases/user-mesh/tunnel.geo is a 0.6 m x 0.4 m block with an elliptical tunnel off the block's
# centre, tilted 20 degrees; its physical names are the user's ("tunnel_wall", "far_boundary",
# "sandstone"), and the mesh_label_* keys below tell breakout which plays which role: the
# Dirichlet pressure darcy_P_w acts on 'well' (here the tunnel wall), darcy_P_o on 'outer' (here
# the block's four sides). A drained tunnel (p = 0) in a rock at 1 MPa pore pressure: the flow
# converges on the tunnel, p stays between the two boundary values (the maximum principle). No
# Thiem comparison: the block is not an annulus (the check is a mesh study, -mesh_refine 1, 2).
#   ./build/breakout -options_file cases/user-mesh/darcy.yaml     (from the source folder: the
#   mesh_file path is relative to it)
# Result (2508 cells): p 0..1 MPa, 4.70968e-4 m^2/s per metre into the tunnel, mass balance 2e-15.
# Output: output/user-mesh-darcy/ (summary.json, fields.xmf/.h5 with p, k and the Darcy velocity,
# options.yaml).
output_case: user-mesh-darcy
mesh_file: cases/user-mesh/tunnel.geo   # meshed by gmsh at the sizes h_wall, h_far set in the file
mesh_label_well: tunnel_wall            # the opening: darcy_P_w
mesh_label_outer: far_boundary          # the block's sides: darcy_P_o
mesh_label_rock: sandstone              # the surface
darcy_degree: 1
darcy_P_w: 0              # Pa, drained tunnel
darcy_P_o: 1.0e6          # Pa, far-field pore pressure
darcy_mu: 1.0e-3          # Pa s (water)
darcy_k: 1.0e-13          # m^2 (about 100 mD)
options_left:
