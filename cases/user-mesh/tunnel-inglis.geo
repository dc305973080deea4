// The tunnel of tunnel.geo (the same ellipse, a = 80 mm, b = 45 mm, tilted 20 degrees, centred at
// the origin) in a block of 8 m x 8 m, 50 times the major semi-axis: near enough to an infinite
// plate for Inglis' closed-form wall stresses (docs/tutorial-user-mesh.md, "Is it right?"). A finer
// wall, coarse far away. Same physical names as tunnel.geo.
h_wall = 0.002;
h_far = 0.5;
W = 8;
H = 8;
x0 = -4;
y0 = -4;
Include "tunnel.geo";
