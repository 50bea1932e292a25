/* A flowering stem: a tapering generalized-cylinder stem with leaves in a 137.5°
   phyllotaxis. Each leaf is a generalized cylinder swept from an open contour
   (leaf.con), widening then narrowing to its tip as it bends away from the stem; the
   stem ends in a flower of five Bezier petals (petal.s) around a round centre.
   Colours are the materials of stem.mat (1 stem, 2 leaf, 3 petal, 4 centre).
   Written for sprig's examples. */

#define N 10          /* internodes */
#define DIV 137.5     /* divergence angle */

Lsystem: 1
derivation length: N + 1
Axiom: ;(1) !(0.6) @Gs A(1)

/* Apex: an internode of the stem, a leaf, the next apex; then the flower. */
A(k) : k <= N --> !(0.6 * (1 - k / (N + 3))) f(1.2) @Gc(3) [ L(k) ] /(DIV) A(k + 1)
A(k) : k > N --> f(0.8) @Ge(3) K

homomorphism
maximum depth: 2

/* A leaf of size s, smaller towards the top: petiole, then a blade whose width follows
   a leaf's outline while it bends down. */
L(k) --> ;(2) @#(1) @!(10) &(50) !(0.08) @Gs
	f(0.3) @Gc(2) &(6) !(0.9 * (1.6 - k / 10)) f(0.9 * (1.6 - k / 10)) @Gc(3)
	&(10) !(1.2 * (1.6 - k / 10)) f(1.0 * (1.6 - k / 10)) @Gc(3)
	&(14) !(0.9 * (1.6 - k / 10)) f(1.0 * (1.6 - k / 10)) @Gc(3)
	&(18) !(0.01) f(0.9 * (1.6 - k / 10)) @Ge(3)
K --> [ ;(4) @O(0.5) ] ;(3) P /(72) P /(72) P /(72) P /(72) P
P --> [ &(60) ~p(2.4) ]
endlsystem
