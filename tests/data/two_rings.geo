// Annulus R_w = 0.5 < r < R_o = 3 split at R_1 = 1 into a "damaged" inner ring and the "intact"
// rock, with physical names other than breakout's (mapped with -mesh_label_well borehole
// -mesh_label_outer farfield). Used by the region-permeability and label-mapping tests.
h = 0.1;
Point(1) = {0, 0, 0, h};
r[] = {0.5, 1.0, 3.0};
For i In {0:2}
  Point(10*i+2) = { r[i], 0, 0, h};  Point(10*i+3) = {0,  r[i], 0, h};
  Point(10*i+4) = {-r[i], 0, 0, h};  Point(10*i+5) = {0, -r[i], 0, h};
  Circle(10*i+2) = {10*i+2, 1, 10*i+3};  Circle(10*i+3) = {10*i+3, 1, 10*i+4};
  Circle(10*i+4) = {10*i+4, 1, 10*i+5};  Circle(10*i+5) = {10*i+5, 1, 10*i+2};
  Curve Loop(i+1) = {10*i+2, 10*i+3, 10*i+4, 10*i+5};
EndFor
Plane Surface(1) = {2, 1};
Plane Surface(2) = {3, 2};
Physical Curve("borehole") = {2, 3, 4, 5};
Physical Curve("farfield") = {22, 23, 24, 25};
Physical Surface("damaged") = {1};
Physical Surface("intact") = {2};
