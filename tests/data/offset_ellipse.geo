// A user's geometry that is not an annulus: a 2 m x 1.5 m block with an elliptical opening
// (semi-axes 0.3 and 0.15 m) off the centre and tilted 25 degrees, physical names of the user's
// own (mapped with -mesh_label_well opening -mesh_label_outer sides -mesh_label_rock block).
// Used by the pore-pressure-follows-the-mesh tests: the analytic Thiem field does not apply here.
h = 0.08;
Point(1) = {-1.0, -0.75, 0, h};
Point(2) = { 1.0, -0.75, 0, h};
Point(3) = { 1.0,  0.75, 0, h};
Point(4) = {-1.0,  0.75, 0, h};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};
cx = 0.25; cy = 0.1; a = 0.3; b = 0.15; t = 25 * Pi / 180;
Point(10) = {cx, cy, 0, h / 3};
Point(11) = {cx + a * Cos(t), cy + a * Sin(t), 0, h / 3};
Point(12) = {cx - b * Sin(t), cy + b * Cos(t), 0, h / 3};
Point(13) = {cx - a * Cos(t), cy - a * Sin(t), 0, h / 3};
Point(14) = {cx + b * Sin(t), cy - b * Cos(t), 0, h / 3};
Ellipse(11) = {11, 10, 11, 12};
Ellipse(12) = {12, 10, 13, 13};
Ellipse(13) = {13, 10, 13, 14};
Ellipse(14) = {14, 10, 11, 11};
Curve Loop(2) = {11, 12, 13, 14};
Plane Surface(1) = {1, 2};
Physical Curve("opening") = {11, 12, 13, 14};
Physical Curve("sides") = {1, 2, 3, 4};
Physical Surface("block") = {1};
