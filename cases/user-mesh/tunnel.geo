// A user's own geometry for breakout (docs/tutorial-user-mesh.md): a 0.6 m x 0.4 m block of
// sandstone with an elliptical tunnel that is off the block's centre and tilted 20 degrees. The
// tunnel's centre is the coordinate origin: what breakout measures about "the hole" (the wall
// ray of -output_profile_angle, -fdem_fracture_radius, -fdem_removal_diameter) is centred there.
// Physical names are the user's, not breakout's: the case files map them with
//   -mesh_label_well tunnel_wall -mesh_label_outer far_boundary -mesh_label_rock sandstone
// Mesh it alone with: gmsh -2 cases/user-mesh/tunnel.geo  (breakout runs gmsh itself on -mesh_file).

// Parameters. DefineConstant gives a default that a file including this one may set first
// (cases/user-mesh/tunnel-inglis.geo: the same tunnel in a large block; the tutorial's test: a
// coarse mesh). Element sizes [m]: h_wall on the tunnel wall, h_far on the block's sides (gmsh
// grades linearly in between).
DefineConstant[ h_wall = 0.005, h_far = 0.025 ];
// Block: W x H [m], its lower left corner at (x0, y0): x in [-0.24, 0.36], y in [-0.17, 0.23].
DefineConstant[ W = 0.6, H = 0.4, x0 = -0.24, y0 = -0.17 ];
// Tunnel: an ellipse of semi-axes a (major) and b (minor) [m] centred at the origin, its major
// axis at the angle tilt [deg] from the x axis.
DefineConstant[ a = 0.08, b = 0.045, tilt = 20 ];

Point(1) = {x0,     y0,     0, h_far};
Point(2) = {x0 + W, y0,     0, h_far};
Point(3) = {x0 + W, y0 + H, 0, h_far};
Point(4) = {x0,     y0 + H, 0, h_far};
Line(1) = {1, 2};  // bottom
Line(2) = {2, 3};  // right
Line(3) = {3, 4};  // top
Line(4) = {4, 1};  // left
Curve Loop(1) = {1, 2, 3, 4};

// The ellipse from four quarter arcs between the ends of its axes (gmsh's Ellipse takes the
// start, the centre, a point on the major axis and the end; each arc spans less than Pi).
c = Cos(tilt * Pi / 180);
s = Sin(tilt * Pi / 180);
Point(10) = {0, 0, 0, h_wall};
Point(11) = { a*c,  a*s, 0, h_wall};  // +major
Point(12) = {-b*s,  b*c, 0, h_wall};  // +minor
Point(13) = {-a*c, -a*s, 0, h_wall};  // -major
Point(14) = { b*s, -b*c, 0, h_wall};  // -minor
Ellipse(11) = {11, 10, 11, 12};
Ellipse(12) = {12, 10, 13, 13};
Ellipse(13) = {13, 10, 13, 14};
Ellipse(14) = {14, 10, 11, 11};
Curve Loop(2) = {11, 12, 13, 14};

Plane Surface(1) = {1, 2};  // the block minus the tunnel

// The names breakout's case files refer to (through -mesh_label_* and -load_rollers). Every
// boundary condition needs a named curve: the tunnel wall (the flow's P_w, the mechanics' tunnel
// pressure), the outer sides (P_o, the confinement or far-field traction), and the two sides the
// mechanics holds with rollers (a curve may belong to several groups); the surface names the rock.
Physical Curve("tunnel_wall") = {11, 12, 13, 14};
Physical Curve("far_boundary") = {1, 2, 3, 4};
Physical Curve("floor") = {1};      // the bottom side: held in y
Physical Curve("west_side") = {4};  // the left side: held in x
Physical Surface("sandstone") = {1};
