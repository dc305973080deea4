// A .geo with a syntax error (for the bad-input tests).
Point(1) = {0, 0, 0
Line(1) = {1, 2};
