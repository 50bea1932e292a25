/* A lilac-like inflorescence for the thesis's lighting study (Fuhrer 2005, §5.4, Fig.
   5.10, Table 5.1): a conical panicle of 477 four-petalled florets on branched
   stalks above two leaves. Petals and leaves are `leaf_bdf` materials (translucency 0.8,
   transparency 0.25, cone angle 15, as Table 5.1's last row), so light passes through the
   panicle. The lighting columns of the table are command-line switches; see
   description.txt. Written for sprig's examples. */

#define N 13          /* branch levels of the panicle */
#define DIV 137.5     /* divergence angle */

Lsystem: 1
seed: 7
derivation length: N + 1
Axiom: Stalk Leaves A(0)

/* The main axis: an internode, a branch whose length falls towards the top, the next. */
A(k) : k < N --> I(k) [ &(55) B(1.5 * (1 - k / N) + 0.3) ] /(DIV) A(k + 1)
A(k) : k >= N --> f(0.2) @Ge(2) Cluster(0.5)

homomorphism
maximum depth: 4

Stalk --> @Mt("lambert", diffuse = (0.25, 0.3, 0.12)) !(0.14) @Gs f(2) @Gc(2)

/* Two opposite leaves below the panicle (default leaf_bdf: a green leaf). */
Leaves --> @Mt("leaf_bdf", diffuse = (0.1, 0.28, 0.05), value = 0.65)
	[ &(60) Leaf ] /(180) [ &(60) Leaf ] /(90)

Leaf --> @#(2) !(0.05) @Gs f(0.4) @Gc(2) &(10) !(1.3) f(1.0) @Gc(3) &(15) !(1.4)
	f(1.0) @Gc(3) &(15) !(0.8) f(1.0) @Gc(3) &(10) !(0.02) f(0.9) @Ge(3)

I(k) --> @Mt("lambert", diffuse = (0.25, 0.3, 0.12)) !(0.12 * (1 - k / (N + 2)))
	f(0.45) @Gc(2)

/* A branch of length s: florets along it and a cluster at its end. */
B(s) --> !(0.04) @Gs f(s / 4) @Gc(2) [ -(50) Cluster(0.2 * s + 0.1) ] f(s / 4) @Gc(2)
	[ +(50) Cluster(0.2 * s + 0.1) ] /(90) f(s / 4) @Gc(2) [ -(50) Cluster(0.2 * s + 0.1) ]
	f(s / 4) @Ge(2) Cluster(0.25 * s + 0.15)

/* Florets on short pedicels around a point. */
Cluster(r) --> [ &(20) Fl(r) ] /(45) [ &(60) Fl(r) ] /(45) [ &(95) Fl(r) ] /(45)
	[ &(40) Fl(r) ] /(45) [ &(80) Fl(r) ] /(45) [ &(30) Fl(r) ] /(45) [ &(70) Fl(r) ]
	/(45) [ &(50) Fl(0.9 * r) ] [ Fl(0.8 * r) ]

/* A floret: pedicel, tube, four petals spread flat. */
Fl(r) --> !(0.012) F(r) @Mt("leaf_bdf", diffuse = (0.45, 0.3, 0.6),
		specular = (0.03, 0.03, 0.03), specular_power = 15, value = 0.85,
		saturation = 0.9, translucency = 0.8, transparency = 0.25, cone_angle = 15)
	/(ran(90)) Petal /(90) Petal /(90) Petal /(90) Petal
Petal --> [ &(75) @#(1) !(0.015) @Gs f(0.03) @Gc(2) !(0.13) f(0.13) @Gc(2) !(0.09)
	f(0.09) @Gc(2) !(0.008) f(0.06) @Ge(2) ]
endlsystem
