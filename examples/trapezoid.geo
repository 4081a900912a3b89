// A trapezoidal membrane panel with named edges, a pin segment and a named corner:
// the geometry of examples/trapezoid.msh (which examples/make_trapezoid_msh.py writes
// without Gmsh). In Gmsh:  gmsh -2 -format msh22 trapezoid.geo -o trapezoid.msh
// Units mm. The pin is the middle fifth of the head CD (an even number of segments,
// a node at its middle, where its cable is attached).

along = 20;   // cells along the foot and the head (a multiple of 10)
up = 12;      // cells up the luff and the leech

Point(1) = {0, 0, 0};        // A
Point(2) = {400, 0, 0};      // B
Point(3) = {320, 240, 0};    // C, the peak
Point(4) = {0, 300, 0};      // D
Point(5) = {0.6 * 320 + 0.4 * 0, 0.6 * 240 + 0.4 * 300, 0};   // the pin's ends on CD
Point(6) = {0.4 * 320 + 0.6 * 0, 0.4 * 240 + 0.6 * 300, 0};

Line(1) = {1, 2};            // foot
Line(2) = {2, 3};            // leech
Line(3) = {3, 5};            // head, C side
Line(4) = {5, 6};            // pin
Line(5) = {6, 4};            // head, D side
Line(6) = {4, 1};            // luff

Curve Loop(1) = {1, 2, 3, 4, 5, 6};
Plane Surface(1) = {1};

Transfinite Curve{1} = along + 1;
Transfinite Curve{3, 5} = 0.4 * along + 1;
Transfinite Curve{4} = 0.2 * along + 1;
Transfinite Curve{2, 6} = up + 1;
Transfinite Surface{1} = {1, 2, 3, 4};
Recombine Surface{1};

Physical Curve("foot") = {1};
Physical Curve("leech") = {2};
Physical Curve("head") = {3, 5};
Physical Curve("pin") = {4};
Physical Curve("luff") = {6};
Physical Point("peak") = {3};
Physical Surface("panel") = {1};
