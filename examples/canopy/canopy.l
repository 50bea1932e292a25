/* A leafy canopy: a trunk that forks into three branches again and again (seven
   levels, 2187 branch tips), each tip carrying two leaves swept from an open contour.
   About a million triangles: the model the renderer's benchmark and the comparison with
   Mitsuba use. Colours: canopy.mat (1 bark, 2 leaf front, 3 leaf back).
   Written for sprig's examples. */

#define DEPTH 7

Lsystem: 1
derivation length: DEPTH + 1
Axiom: ;(1) !(0.8) B(0)

B(k) : k < DEPTH --> !(0.8 * 0.62 ^ k) F(3.2 * 0.72 ^ k)
	[ &(38) /(0) B(k + 1) ] [ &(38) /(120) B(k + 1) ] [ &(38) /(240) B(k + 1) ] /(37)
B(k) : k >= DEPTH --> [ /(90) &(50) L ] [ /(270) &(50) L ]

homomorphism

/* A leaf: a petiole, then a blade widening and narrowing as it droops. */
L --> ;(2) @;(3) @#(1) @!(10) !(0.02) @Gs f(0.1) @Gc(2) !(0.35) f(0.35) &(10) @Gc(3)
	!(0.42) f(0.35) &(10) @Gc(3) !(0.3) f(0.3) &(10) @Gc(3) !(0.01) f(0.25) @Ge(3)
endlsystem
